#!/usr/bin/env bash
# A robot that cannot get anywhere says so (#14, items 3 and 4), embedded and across processes:
# test/data/parked gives one robot two transports whose corridors cross, so it parks in the
# crossing with nothing stalled. Both runs must fail (the tasks do not complete), log that the
# robot has not moved and why, and end with the same summary line.
# Usage: parked.sh <comutar executable> <scenario dir> <domain id>
set -euo pipefail
comutar=$1
dir=$2
domain=$3
source "$(dirname "$0")/prologue.sh"
test_prologue parked

summary='crosser at .* 0 stall(s), has not moved for [0-9.]* s (admissible motions exist but none gets it anywhere'
rc=0
"$comutar" sim "$dir/scenario.json" --no-images > "$work/embedded.log" 2>&1 || rc=$?
[[ $rc -eq 1 ]] || fail "embedded: exit $rc, not 1"
grep -q "\[crosser\] has not moved for 3.0 s although an action asks it to" "$work/embedded.log" || fail "embedded: no log line"
grep -q "$summary" "$work/embedded.log" || fail "embedded: the summary does not say it"
rc=0
"$comutar" sim "$dir/scenario.json" --processes --speed 4 -d "$domain" -w 20 -o "$work/out" --no-images \
  > "$work/processes.log" 2>&1 || rc=$?
[[ $rc -eq 1 ]] || fail "across processes: exit $rc, not 1"
grep -q "robot crosser has not moved for [0-9.]* s: admissible motions exist" "$work/processes.log" ||
  fail "across processes: the simulator's log does not say it"
grep -q "\[crosser\] has not moved for 3.0 s" "$work/out/crosser.log" || fail "across processes: the robot's log does not say it"
grep -q "\[sim\] $summary" "$work/processes.log" || fail "across processes: the summary does not say it"
cat "$work/embedded.log" "$work/processes.log"
echo "parked: the robot said it had not moved, embedded and across processes"
