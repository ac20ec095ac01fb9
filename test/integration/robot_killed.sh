#!/usr/bin/env bash
# The distributed mode's fault test (one process per robot, the simulator as its own process):
# robot 1 wins the transport; mid-task its process is killed (SIGKILL: no goodbye). The
# auctioneer (sim-server) sees it leave the domain once its liveliness lapses, re-auctions what
# remains, robot 2 wins and finishes it: every task completes.
# Usage: robot_killed.sh <comutar executable> <scenario dir> <domain id>
set -euo pipefail
comutar=$1
dir=$2
domain=$3
source "$(dirname "$0")/prologue.sh"
test_prologue kill

"$comutar" sim-server "$dir/kill.json" -d "$domain" -w 20 --speed 2 > "$work/sim.log" 2>&1 &
sim=$!
pids+=($sim)
"$comutar" robot "$dir/r1.json" --sim-bridge --world "$dir/world.json" -d "$domain" -w 20 > "$work/r1.log" 2>&1 &
r1=$!
pids+=($r1)
"$comutar" robot "$dir/r2.json" --sim-bridge --world "$dir/world.json" -d "$domain" -w 20 > "$work/r2.log" 2>&1 &
pids+=($!)
for _ in $(seq 200); do
  grep -q "auction transport (transport): won by r1" "$work/sim.log" && break
  sleep 0.1
done
grep -q "auction transport (transport): won by r1" "$work/sim.log" || fail "r1 did not win the transport"
sleep 4  # about 8 s of simulated time into the task
kill -9 "$r1"
wait "$sim" || fail "the simulator failed"
cat "$work/sim.log"
# Whichever comes first: its reports stop (stale_after), or its liveliness lapses (it left the domain).
grep -Eq "task transport: r1 (is gone|has not reported)" "$work/sim.log" || fail "the auctioneer did not notice r1's death"
grep -q "auction transport (transport): won by r2" "$work/sim.log" || fail "r2 did not win what remained"
grep -q "\[sim\] task transport: completed at .* by r2" "$work/sim.log" || fail "r2 did not complete the transport"
grep -q "\[sim\] all tasks completed" "$work/sim.log" || fail "not every task completed"
echo "robot_killed: r1 killed mid-task; $(grep 'all tasks completed' "$work/sim.log")"
