#!/usr/bin/env bash
# A robot process of `comutar sim --processes` paused for 4 s (SIGSTOP) and resumed goes on: it
# does not take its own pause for the simulator's clock standing still (issue #16: it used to
# exit through the 3 s clock watchdog on resume), and the run still completes its task.
# Usage: paused_robot_resumes.sh <comutar executable> <scenario dir> <domain id>
set -euo pipefail
comutar=$1
dir=$2
domain=$3
source "$(dirname "$0")/prologue.sh"
test_prologue paused_robot_resumes

"$comutar" sim "$dir/kill.json" --processes --speed 2 -d "$domain" -w 20 -o "$work/out" --no-images \
  > "$work/sim.log" 2>&1 &
pids+=($!)
sim=$!
wait_for "$work/sim.log" "auction transport (transport): won by r1" 30 || fail "r1 did not win the transport"
pid=$(sed -n 's/.*started robot r2 (pid \([0-9]*\),.*/\1/p' "$work/sim.log")
[[ -n "$pid" ]] || fail "no pid for r2's process"
kill -STOP "$pid"
sleep 4
kill -CONT "$pid"
sleep 2
kill -0 "$pid" 2>/dev/null || fail "r2 exited on resume"
if grep -q "stood still" "$work/out/r2.log"; then fail "r2 took its pause for the simulator's silence"; fi
wait "$sim" || fail "the run failed"
grep -q "\[sim\] all tasks completed" "$work/sim.log" || fail "not every task completed"
if grep -q "the process of robot r2 ended on its own" "$work/sim.log"; then fail "r2's process ended during the run"; fi
echo "paused robot resumes: r2 paused 4 s went on; $(grep 'all tasks completed' "$work/sim.log")"
