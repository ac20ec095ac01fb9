#!/usr/bin/env bash
# A comutar robot drives a ROS 2 base through its standard topics only (docs/ros2.md): ros2_base
# is a Cyclone DDS program built from the installed IDL that publishes nav_msgs/Odometry and
# sensor_msgs/LaserScan and obeys geometry_msgs/Twist, as a base's driver does. The robot
# (`comutar robot --devices ros2`, on the system's clock) joins the domain, is awarded a
# transport by `comutar announce`, and drives the base from (0, 0) past (0.5, 0) to (1.5, 0).
#   drive: the base asserts the Twist stream and its final pose near (1.5, 0).
#   blind: the base's odometry stops 2 s into the drive, for 3 s; the robot must stop the base
#          (only zero Twists from 0.6 s later until odometry resumes), say so, fail its pose
#          action, and recover it once odometry is back.
#   drive also: cyclone_peer, built from the same installed IDL, decodes r1's presence and the
#          auction's announcement and award.
# Both: r1 is the ROS 2 node /r1 on ros_discovery_info, in Jazzy's layout (drive) and, with
# ROS_DISTRO=humble, in Humble's 24-byte one (blind).
# Usage: ros2_robot.sh <comutar> <ros2_base> <cyclone_peer> <manifest> <domain> drive|blind
set -euo pipefail
comutar=$1
base=$2
peer=$3
manifest=$4
domain=$5
case=$6
source "$(dirname "$0")/../integration/prologue.sh"
test_prologue "ros2_$case"

stops=""
[[ "$case" == blind ]] && stops=2
"$base" base "$domain" r1 24 $stops > "$work/base.log" 2>&1 &
base_pid=$!
pids+=($base_pid)
# The ROS 2 graph in Jazzy's layout (drive) and in Humble's (blind), as $ROS_DISTRO says.
distro=jazzy layout=""
[[ "$case" == blind ]] && distro=humble layout=humble
ROS_DISTRO=$distro "$comutar" robot "$manifest" --devices ros2 -d "$domain" -w 10 -t 26 > "$work/robot.log" 2>&1 &
pids+=($!)
wait_for "$work/robot.log" "DDS participant" 10 || fail "the robot did not start"
"$base" nodes "$domain" r1 10 $layout > "$work/nodes.log" 2>&1 ||
  fail "the robot is not the ROS 2 node /r1 on ros_discovery_info ($distro's layout)"
grep -q "^node / r1 readers" "$work/nodes.log" || fail "r1 is not in the root namespace: $(cat "$work/nodes.log")"
if [[ "$case" == drive ]]; then  # comutar's own topics decoded by the same vendor's program, as installed
  "$peer" presence "$domain" r1 10 > "$work/presence.log" 2>&1 || fail "Cyclone did not decode r1's presence"
  "$peer" auction "$domain" 20 > "$work/auction.log" 2>&1 &
  auction_pid=$!
  sleep 1  # its readers matched before the round opens (a volatile topic)
fi
"$comutar" announce transport --id t1 -p producer_x=0.5 -p producer_y=0 -p consumer_x=1.5 -p consumer_y=0 -p trips=1 -p tolerance=0.1 \
  -d "$domain" -w 10 > "$work/announce.log" 2>&1 || fail "the transport was not awarded"
grep -q "won by r1/transport" "$work/announce.log" || fail "r1 did not win the transport"
wait "$base_pid" || fail "the base got no Twist"
cat "$work/base.log"
read -r _ twists _ nonzero < <(grep "^twists" "$work/base.log")
read -r _ blind < <(grep "^blind_nonzero" "$work/base.log")
read -r _ x y _ < <(grep "^final" "$work/base.log")
# The robot commands its drive every control period (0.1 s): 2 s of driving are some 20 Twists.
min=20
[[ "$case" == blind ]] && min=10
(( nonzero >= min )) || fail "only $nonzero non-zero Twists of $twists reached the base"
if [[ "$case" == drive ]]; then
  # The transport counts a visit within its tolerance (0.1 m here) and the base coasts to a stop.
  awk -v x="$x" -v y="$y" 'BEGIN { exit !(x > 1.3 && x < 1.7 && y > -0.2 && y < 0.2) }' ||
    fail "the base ended at ($x, $y), not within 0.2 m of (1.5, 0)"
  wait "$auction_pid" || fail "Cyclone decoded no award"
  grep -q "^robot r1 .* actions laser localize detect avoid transport survey" "$work/presence.log" || fail "r1's presence misread"
  grep -q "^announce .* t1 transport" "$work/auction.log" || fail "the announcement misread"
  grep -q "^award .* t1 r1/transport " "$work/auction.log" || fail "the award misread"
  echo "ros2_robot drive: $twists Twists ($nonzero non-zero), the base ended at ($x, $y); presence and auction decoded"
else
  (( blind == 0 )) || fail "$blind non-zero Twists reached the base after its odometry stopped"
  wait_for "$work/robot.log" "odometry on rt/r1/odom is stale" 5 || fail "the robot did not say its odometry was stale"
  grep -q "the base is stopped (zero Twist); failed localize" "$work/robot.log" || fail "the pose action did not fail"
  grep -q "odometry on rt/r1/odom is back; localize, .*transport.* may take tasks again" "$work/robot.log" ||
    fail "the robot did not recover its pose action when odometry came back"
  echo "ros2_robot blind: $nonzero non-zero Twists, none while odometry was gone; localize failed, then recovered"
fi
