#!/usr/bin/env bash
# A robot blocked by another that does not move says whose body blocks it (issue #16, item 4):
# test/data/blocked sends mover's transport straight through parked, a robot that accomplishes
# nothing and stands where it was put. Across processes the simulator must say that mover has
# not moved, against parked's body, which has not moved either; and the task is given up (10 s
# in this scenario) rather than wedged to the end.
# Usage: blocked_by_a_still_robot.sh <comutar executable> <scenario dir> <domain id>
set -euo pipefail
comutar=$1
dir=$2
domain=$3
source "$(dirname "$0")/../integration/prologue.sh"
test_prologue blocked_by_a_still_robot

rc=0
"$comutar" sim "$dir/scenario.json" --processes --speed 4 -d "$domain" -w 20 -o "$work/out" --no-images \
  > "$work/sim.log" 2>&1 || rc=$?
[[ $rc -eq 1 ]] || fail "exit $rc, not 1 (the task cannot complete)"
line=$(grep -m1 "robot mover has not moved for [0-9.]* s: .*; against parked's body ([0-9.]* m apart), which has not moved for [0-9.]* s" \
  "$work/sim.log" || true)
[[ -n "$line" ]] || fail "the simulator does not say which body blocks mover"
grep -q "task deliver: mover made no progress for [0-9.]* s at [0-9]*%; it gives the task up" "$work/sim.log" ||
  fail "the task was not given up"
echo "blocked: ${line#*\] }"
