#!/usr/bin/env bash
# `comutar sim --processes --robots-per-process N` (docs/fleet.md): the robots that stay from
# start to end run N to a process, `comutar fleet --sim-bridge`, one DDS participant hosting them
# all, each still its own robot on the wire.
#   - Fig. 4 with both robots in one process: the auction forms the coalition right/export_data
#     -> left/import_data -> left/push_box between two robots of one participant (their data
#     still goes over DDS), and the box reaches its goal.
#   - The process that hosts both robots is killed mid-transport: the simulator says each robot's
#     process ended, with the signal and the fleet's log; the process is started again
#     (--restart-after) and the transport completes.
#   - Under DDS Security a certificate names one robot: the two robots of one process each have a
#     participant of their own, with its own identity, and each corner's task goes to its robot.
#   - Bad inputs: without --processes, 0 robots per process, a fleet given one robot's identity or
#     a folder without one of its robots', a bridged fleet with no simulator on the domain: each a
#     clear error.
# Usage: fleet_processes.sh <comutar executable> <box_push dir> <transport_survey dir> <nearest dir> <domain id>
set -euo pipefail
comutar=$1
push=$2
survey=$3
nearest=$4
domain=$5
source "$(dirname "$0")/prologue.sh"
test_prologue fleet_processes

expect_error 2 embedded.log "error: --robots-per-process groups robot processes: it needs --processes" \
  "--robots-per-process without --processes" -- "$comutar" sim "$push/fig4.json" --robots-per-process 2 --no-images
expect_error 2 zero.log "robots-per-process" "0 robots per process" -- \
  "$comutar" sim "$push/fig4.json" --processes --robots-per-process 0 -d "$domain" --no-images
"$comutar" security init "$work/pki" -p sim:simulator,dispatcher:dispatcher,sw:robot,ne:robot,left:robot > "$work/pki.log" 2>&1 ||
  fail "security init failed"
expect_error 1 one_identity.log "is one participant's identity; a fleet takes the folder of its robots' identities" \
  "a fleet given one robot's identity" -- "$comutar" fleet "$push/blind.json" --security "$work/pki/left" -d "$domain" -t 1
expect_error 1 no_identity.log "robot 'right': .*(a secured fleet takes each robot's identity from $work/pki/<robot id>)" \
  "a secured fleet robot without an identity" -- "$comutar" fleet "$push/blind.json" "$push/right.json" --security "$work/pki" -d "$domain" -t 1
expect_error 1 lonely.log "no clock on rt/clock on domain $domain (start the simulator first" "a bridged fleet without a simulator" -- \
  "$comutar" fleet "$push/left.json" "$push/right.json" --sim-bridge -d "$domain" -w 1
echo "fleet_processes: bad inputs refused"

"$comutar" sim "$push/fig4.json" --processes --robots-per-process 2 -d "$domain" -w 20 --speed 1.25 -o "$work/push" \
  --no-images > "$work/push.log" 2>&1 || fail "the Fig. 4 run failed"
cat "$work/push.log"
grep -q "started robots left right in one process (pid [0-9]*, log $work/push/fleet_1.log)" "$work/push.log" ||
  fail "left and right were not started in one process"
[ "$(grep -c "\] started robot " "$work/push.log")" = 0 ] || fail "a robot had a process of its own"
grep -q "s simulated in [0-9.]* s, up to 2 robots per process" "$work/push.log" || fail "the summary does not say how robots ran"
grep -q "2 robots (left right) on DDS participant 'fleet'" "$work/push/fleet_1.log" || fail "the fleet did not host both"
fig4_coalition "$work/push.log"
grep -q "\[right t=[0-9.]*\] task push_left .*in the coalition of left/push_box, started" "$work/push/fleet_1.log" ||
  fail "right did not start its members of the left push"
grep -q "\[sim\] all tasks completed" "$work/push.log" || fail "not every task completed"
box_at_goal "$work/push.log"
echo "fleet_processes: two robots of one process formed the Fig. 4 coalition and pushed the box to ($box)"

"$comutar" sim "$survey/kill.json" --processes --robots-per-process 2 --restart-after 3 --speed 2 -d "$domain" -w 20 \
  -o "$work/kill" --no-images > "$work/kill.log" 2>&1 &
sim=$!
pids+=($sim)
wait_for "$work/kill.log" "auction transport (transport): won by r1" 40 || fail "r1 did not win the transport"
pid=$(sed -n 's/.*started robots r1 r2 in one process (pid \([0-9]*\),.*/\1/p' "$work/kill.log")
[[ -n "$pid" ]] || fail "no pid for the process of r1 and r2"
sleep 2
kill -9 "$pid"
wait "$sim" || fail "the run failed after the fleet's process was killed"
cat "$work/kill.log"
for r in r1 r2; do
  grep -q "the process of robot $r ended on its own (killed by signal 9); its log: $work/kill/fleet_1.log; it restarts" \
    "$work/kill.log" || fail "the end of $r's process was not reported with its signal and log"
  grep -q "robot $r restarts" "$work/kill.log" || fail "$r was not restarted"
done
[ "$(grep -c "started robots r1 r2 in one process" "$work/kill.log")" = 2 ] || fail "the fleet was not started again as one process"
# The scenario's script runs in the fleet's process, each robot's steps at their times, again after the restart.
for step in "r1 t=0.00\] t=0.0 activate r1/localize: ok" "r2 t=0.00\] t=0.0 activate r2/avoid: ok" \
  "r1 t=[1-9][0-9.]*\] t=[1-9][0-9.]* activate r1/localize: ok"; do
  grep -q "\[$step" "$work/kill/fleet_1.log" || fail "the fleet's log lacks [$step"
done
# Started again mid-run, the robots hear the clock before their odometry: it is not stale at once.
if grep -q "odometry on rt/r[12]/odom is stale (nothing for [1-9][0-9]*\.[0-9]* s)" "$work/kill/fleet_1.log"; then
  fail "a restarted robot judged its odometry stale by a clock it had not heard yet"
fi
grep -q "task transport: completed at t=[0-9.]* by r[12]" "$work/kill.log" || fail "the transport did not complete"
echo "fleet_processes: the fleet's process was killed, started again, and the transport completed"

"$comutar" sim "$nearest/scenario.json" --processes --robots-per-process 2 --speed 4 -d "$domain" -w 20 -o "$work/secure" \
  --no-images --security "$work/pki/sim" > "$work/secure.log" 2>&1 || fail "the secured run, two robots per process, failed"
grep -q "started robots sw ne in one process" "$work/secure.log" || fail "sw and ne were not started in one process"
grep -q "a participant per robot (DDS Security: a certificate names one robot), the first participant 'sw'.*DDS Security as 'sw' (robot" \
  "$work/secure/fleet_1.log" || fail "the secured fleet does not say each robot has its participant"
grep -q "task sw_corner: completed at t=[0-9.]* by sw," "$work/secure.log" || fail "the south-west task was not done by sw"
grep -q "task ne_corner: completed at t=[0-9.]* by ne," "$work/secure.log" || fail "the north-east task was not done by ne"
if grep -q "topic not found in allow rule" "$work/secure.log" "$work/secure/"*.log; then fail "a process wrote outside its role"; fi
echo "fleet_processes: under DDS Security, sw and ne shared a process, each on its own secured participant, and did their corners"
