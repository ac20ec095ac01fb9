#!/usr/bin/env bash
# Two robot processes on one machine (the distributed mode): r1 runs its laser on the
# simulator; r2 discovers r1, queries its range-data with a rate and a window, and must
# receive what the QoS promises: 5 Hz (downsampled from the 10 Hz laser) for the query's 2 s,
# then the connection is torn down. Both see each other join; r1 sees r2 leave.
# Usage: distributed.sh <comutar executable> <test data dir> <domain id>
set -euo pipefail
comutar=$1
data=$2
domain=$3
source "$(dirname "$0")/prologue.sh"
test_prologue distributed

"$comutar" robot "$data/r1.json" --world "$data/world.json" --activate laser,localize -d "$domain" -t 8 \
  > "$work/r1.log" 2>&1 &
r1_pid=$!
pids+=($r1_pid)
"$comutar" robot "$data/r2.json" --world "$data/world.json" --pose -2 0 0 -d "$domain" -t 5 -w 5 \
  -q "RANGE_DATA,r1,[0:-1s],ANY,5Hz,ANY,2s" > "$work/r2.log" 2>&1
wait $r1_pid
cat "$work/r1.log" "$work/r2.log"

grep -q "robot r1 joined" "$work/r2.log" || fail "r2 did not discover r1"
grep -q "robot r2 joined" "$work/r1.log" || fail "r1 did not discover r2"
grep -q "robot r2 left" "$work/r1.log" || fail "r1 did not see r2 leave"
grep -q "connected to r1/laser on rt/r1/laser/scan" "$work/r2.log" || fail "r2 did not connect to r1's laser"
grep -q "reliability=best_effort durability=volatile" "$work/r2.log" || fail "a reactive query must be best effort, volatile"
grep -q "connection closed after its duration" "$work/r2.log" || fail "the connection outlived the query's duration"
n=$(grep -c "sample range-data" "$work/r2.log")
[[ $n -ge 9 && $n -le 11 ]] || fail "expected 10 samples (5 Hz for 2 s), got $n"
# Every sample carries the whole scan, and none comes sooner than 1/5 s after the previous one.
[[ $(grep "sample range-data" "$work/r2.log" | grep -vc "ranges=181") -eq 0 ]] || fail "truncated scans"
grep "sample range-data" "$work/r2.log" | sed 's/.*stamp=\([0-9.]*\).*/\1/' |
  awk 'NR > 1 && $1 - prev < 0.2 - 1e-6 { bad = 1 } { prev = $1 } END { exit bad }' || fail "samples closer than 0.2 s"
echo "distributed: $n samples at 5 Hz over DDS between two robot processes"
