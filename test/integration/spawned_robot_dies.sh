#!/usr/bin/env bash
# A robot process that `comutar sim --processes` started dies mid-run (SIGKILL): the simulator
# says so at once, with the signal and where the robot's log is, and the run goes on (its task
# is re-auctioned to the robot left, which completes it). Its dispatcher process dies: the run
# stops and fails, saying so.
# Usage: spawned_robot_dies.sh <comutar executable> <scenario dir> <domain id>
set -euo pipefail
comutar=$1
dir=$2
domain=$3
source "$(dirname "$0")/prologue.sh"
test_prologue spawned_robot_dies

"$comutar" sim "$dir/kill.json" --processes --speed 2 -d "$domain" -w 20 -o "$work/out" --no-images \
  > "$work/sim.log" 2>&1 &
pids+=($!)
sim=$!
wait_for "$work/sim.log" "auction transport (transport): won by r1" 30 || fail "r1 did not win the transport"
pid=$(sed -n 's/.*started robot r1 (pid \([0-9]*\),.*/\1/p' "$work/sim.log")
[[ -n "$pid" ]] || fail "no pid for r1's process"
sleep 2
kill -9 "$pid"
wait "$sim" || true
cat "$work/sim.log"
grep -q "the process of robot r1 ended on its own (killed by signal 9); its log: $work/out/r1.log" "$work/sim.log" ||
  fail "r1's death was not reported with its signal and log"
grep -q "auction transport (transport): won by r2" "$work/sim.log" || fail "r2 did not take what remained"
echo "spawned robot dies: reported, and its task went to r2"

# The dispatcher process the run started dies mid-run: the run stops, says so, and fails.
"$comutar" sim "$dir/kill.json" --processes --speed 2 -d "$domain" -w 20 -o "$work/out2" --no-images \
  > "$work/sim2.log" 2>&1 &
pids+=($!)
sim=$!
wait_for "$work/sim2.log" "auction transport (transport): won by" 30 || fail "the transport was not allocated"
pid=$(sed -n 's/.*started the dispatcher (pid \([0-9]*\),.*/\1/p' "$work/sim2.log")
[[ -n "$pid" ]] || fail "no pid for the dispatcher's process"
kill -9 "$pid"
set +e
wait "$sim"
code=$?
set -e
[ "$code" = 1 ] || fail "the run went on (exit $code) without its dispatcher"
grep -q "the dispatcher process ended on its own (killed by signal 9)" "$work/sim2.log" ||
  fail "the dispatcher's death was not reported with its signal"
grep -q "error: the dispatcher process ended on its own (killed by signal 9); every task and step so far is in $work/out2/tasks.db" \
  "$work/sim2.log" || fail "the error does not say where the tasks are"
echo "spawned dispatcher dies: the run stops with exit 1 and says where its tasks are"
