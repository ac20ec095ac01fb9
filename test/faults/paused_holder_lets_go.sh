#!/usr/bin/env bash
# Fencing (issue #16): the holder of a task, paused (SIGSTOP) about 6 s while it drives,
# loses the task to another robot; resumed, it lets the task go (or takes the withdraw sent
# meanwhile) before it moves again and never
# drives it beside its successor. Checked from the robots' own records: r1 does not move from the
# moment r2 reports the task started to the end of the run, and r2 completes it.
# Usage: paused_holder_lets_go.sh <comutar executable> <scenario dir> <domain id>
set -euo pipefail
comutar=$1
dir=$2
domain=$3
source "$(dirname "$0")/../integration/prologue.sh"
test_prologue paused_holder_lets_go

"$comutar" sim "$dir/kill.json" --processes --speed 2 -d "$domain" -w 20 -o "$work/out" --no-images \
  > "$work/sim.log" 2>&1 &
pids+=($!)
sim=$!
wait_for "$work/sim.log" "auction transport (transport): won by r1" 30 || fail "r1 did not win the transport"
sleep 2  # r1 under way
pid=$(sed -n 's/.*started robot r1 (pid \([0-9]*\),.*/\1/p' "$work/sim.log")
[[ -n "$pid" ]] || fail "no pid for r1's process"
kill -STOP "$pid"
wait_for "$work/sim.log" "auction transport (transport): won by r2" 15 || { kill -CONT "$pid"; fail "the task did not go to r2"; }
sleep 4  # paused about 6 s: past the participant's lease too, so what was sent to r1 meanwhile is lost
kill -CONT "$pid"
wait "$sim" || fail "the run failed"
grep -q "\[sim\] task transport: completed at .* by r2" "$work/sim.log" || fail "r2 did not complete the transport"
started=$(sed -n 's/^\[r2 t=\([0-9.]*\)\] task transport (.*): in the coalition of r2\/transport, started.*/\1/p' "$work/out/r2.log" | tail -1)
[[ -n "$started" ]] || fail "r2 never reported the transport started"
# r1's path from then on (trajectory_r1.csv: t_s,x_m,y_m,...).
moved=$(awk -F, -v t0="$started" 'NR > 1 && $1 >= t0 {
  if (n++) d += sqrt(($2 - x) ^ 2 + ($3 - y) ^ 2); x = $2; y = $3 } END { printf "%.2f", d }' "$work/out/trajectory_r1.csv")
awk -v d="$moved" 'BEGIN { exit !(d < 0.3) }' || fail "r1 drove ${moved} m while r2 held the task (from t=${started})"
# Resumed, r1 lets the task go itself (it measured its gap) or, when the withdraw sent meanwhile
# is delivered first, on that withdraw: either way before its next step.
released=$(grep -m1 -E "task transport \(.*\)(: let go, this process did not run for| withdrawn by)" "$work/out/r1.log" || true)
[[ -n "$released" ]] || fail "r1 did not let the task go"
# And it went on: deaf after the pause, it would have stopped through its clock watchdog.
if grep -q "clock has stood still" "$work/out/r1.log"; then fail "r1 stopped after its pause: it no longer heard the simulator"; fi
echo "paused holder lets go: ${released}; r2 started at t=${started}; r1 moved ${moved} m after; $(grep 'all tasks completed' "$work/sim.log")"
