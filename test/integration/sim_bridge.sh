#!/usr/bin/env bash
# The simulator as its own process, a ROS 2 robot stand-in: `comutar sim-server` runs the
# box-pushing world; two robot processes read their lasers and odometry on rt/<robot>/scan and
# rt/<robot>/odom, send geometry_msgs/Twist on rt/<robot>/cmd_vel, run on rt/clock, and together
# push the 5 kg box 3 m to its goal. `left` has --sim-bridge and the world file; `right` is started
# as any ROS 2 robot on a simulator's clock (--devices ros2 --use-sim-time) and takes the map
# from rt/map. A robot started with --sim-bridge and no simulator on the domain fails clearly.
# Usage: sim_bridge.sh <comutar executable> <scenario dir> <domain id>
set -euo pipefail
comutar=$1
dir=$2
domain=$3
source "$(dirname "$0")/prologue.sh"
test_prologue bridge

if "$comutar" robot "$dir/left.json" --sim-bridge -d "$domain" -w 1 -t 5 > "$work/lonely.log" 2>&1; then
  fail "a bridged robot without a simulator must not run"
fi
grep -q "no clock on rt/clock on domain $domain (start the simulator first" "$work/lonely.log" || fail "unclear error without a simulator"

"$comutar" sim-server "$dir/scenario.json" -d "$domain" --speed 1.25 -t 30 > "$work/sim.log" 2>&1 &
pids+=($!)
"$comutar" robot "$dir/left.json" --sim-bridge --world "$dir/world.json" -a push_box -d "$domain" -w 10 -t 28 \
  > "$work/left.log" 2>&1 &
pids+=($!)
"$comutar" robot "$dir/right.json" --devices ros2 --use-sim-time -a push_box -d "$domain" -w 10 -t 28 \
  > "$work/right.log" 2>&1 &
pids+=($!)
wait "${pids[@]}"
cat "$work/sim.log" "$work/left.log" "$work/right.log"
grep -q "map from rt/map: 180 x 120 cells of 0.05 m" "$work/right.log" || fail "right did not take the map from rt/map"
grep -q "robot right joined" "$work/left.log" || fail "left did not discover right"
box_at_goal "$work/sim.log"
echo "sim_bridge: three processes pushed the box to ($box)"
