#!/usr/bin/env bash
# `comutar sim-server` as a ROS 2 robot stand-in, read by a program that knows only ROS 2's
# standard messages (ros2_base listen, Cyclone DDS, built from the installed IDL): for robot
# `left` it decodes nav_msgs/Odometry on rt/left/odom and sensor_msgs/LaserScan on rt/left/scan,
# the simulated time on rt/clock, the world on rt/map (transient local, read as a late joiner),
# and drives the body forward with geometry_msgs/Twist on rt/left/cmd_vel; the simulator is the
# ROS 2 node /comutar_sim on ros_discovery_info.
# Usage: ros2_sim.sh <comutar> <ros2_base> <scenario dir> <domain>
set -euo pipefail
comutar=$1
base=$2
dir=$3
domain=$4
source "$(dirname "$0")/../integration/prologue.sh"
test_prologue ros2_sim

"$comutar" sim-server "$dir/scenario.json" -d "$domain" -w 2 -t 40 > "$work/sim.log" 2>&1 &
pids+=($!)
wait_for "$work/sim.log" "starting without it" 15 || fail "the simulator did not start"
"$base" listen "$domain" left 30 > "$work/listen.log" 2>&1 || fail "the ROS 2 reader did not decode every topic"
cat "$work/listen.log"
read -r x y < <(sed -n 's/^odom frame=odom child=base_link x=\([-0-9.]*\) y=\([-0-9.]*\) .*/\1 \2/p' "$work/listen.log")
awk -v x="$x" -v y="$y" 'BEGIN { exit !(x > -0.95 && x < -0.8 && y > 0.25 && y < 0.35) }' ||
  fail "odometry at ($x, $y), not near left's start (-0.9, 0.3)"
grep -q "^scan frame=base_scan beams=181 angle_min=-1.5708 angle_max=1.5708" "$work/listen.log" || fail "not the simulated laser"
grep -q "^map frame=map 180x120 res=0.050 origin=-3.00,-3.00" "$work/listen.log" || fail "not the world's map"
occupied=$(sed -n 's/^map .*occupied=\([0-9]*\)/\1/p' "$work/listen.log")
# The pillar (r 0.3 m: ~113 cells of 0.05 m) and the shelf (3 x 0.5 m: 600 cells).
(( occupied > 650 && occupied < 780 )) || fail "$occupied occupied cells, not the pillar and the shelf's ~713"
grep -q "^clock " "$work/listen.log" || fail "no rt/clock"
# ROS 2's graph: the simulator is a node (what `ros2 node list` reads).
"$base" nodes "$domain" comutar_sim 10 > "$work/nodes.log" 2>&1 || fail "no node comutar_sim on ros_discovery_info"
grep -q "^node / comutar_sim readers" "$work/nodes.log" || fail "comutar_sim not in the root namespace"
echo "ros2_sim: $(grep -c . "$work/listen.log") lines decoded, $(grep '^moved' "$work/listen.log")"
