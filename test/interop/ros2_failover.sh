#!/usr/bin/env bash
# Stale odometry on a ROS 2 base moves its task to another robot: two Cyclone ROS 2 bases (r1,
# r2), two comutar robots with --devices ros2 and a dispatcher. r2 believes it starts 3 m further
# along x (localize's start_x), so r1 wins the transport. Its base's odometry stops 2 s into the
# drive: r1 stops the base, its localize fails, its report says so, and the dispatcher re-forms
# the task on r2, whose base drives to the consumer (1.5, 0) in the map: (-1.5, 0) in its odometry.
# Usage: ros2_failover.sh <comutar> <ros2_base> <scenario dir (transport_survey)> <domain>
set -euo pipefail
comutar=$1
base=$2
dir=$3
domain=$4
source "$(dirname "$0")/../integration/prologue.sh"
test_prologue ros2_failover

sed 's/"params": {"rate_hz": 20}}/"params": {"rate_hz": 20, "start_x": 3}}/' "$dir/r2.json" > "$work/r2.json"
grep -q '"start_x": 3' "$work/r2.json" || fail "the test's r2 has no start_x"
"$comutar" dispatcher --store "$work/tasks.db" -d "$domain" > "$work/dispatcher.log" 2>&1 &
pids+=($!)
"$base" base "$domain" r1 30 2 > "$work/base1.log" 2>&1 &
base1=$!
pids+=($base1)
"$base" base "$domain" r2 30 > "$work/base2.log" 2>&1 &
base2=$!
pids+=($base2)
"$comutar" robot "$dir/r1.json" --devices ros2 -d "$domain" -w 10 -t 32 > "$work/r1.log" 2>&1 &
pids+=($!)
"$comutar" robot "$work/r2.json" --devices ros2 -d "$domain" -w 10 -t 32 > "$work/r2.log" 2>&1 &
pids+=($!)
wait_for "$work/dispatcher.log" "is active" 15 || fail "the dispatcher did not become active"
wait_for "$work/r1.log" "DDS participant" 10 && wait_for "$work/r2.log" "DDS participant" 10 || fail "the robots did not start"
sleep 6  # both robots waited for their scans and joined (they wait up to 5 s for a map)
"$comutar" task submit transport --id t1 -p producer_x=0.5 -p producer_y=0 -p consumer_x=1.5 -p consumer_y=0 -p trips=1 \
  -p tolerance=0.1 -d "$domain" -w 10 > "$work/submit.log" 2>&1 || fail "the transport was not submitted"
wait "$base1" || fail "r1's base got no Twist"
wait "$base2" || fail "r2's base got no Twist: the task did not move to r2"
cat "$work/base1.log" "$work/base2.log"
grep -q "task t1 (.*in the coalition of r1/transport, started" "$work/r1.log" || fail "r1 did not start t1 first"
grep -q "odometry on rt/r1/odom is stale" "$work/r1.log" || fail "r1 did not see its odometry go stale"
grep -q "task t1 (.*in the coalition of r2/transport, started" "$work/r2.log" || fail "t1 was not re-formed on r2"
read -r _ blind < <(grep "^blind_nonzero" "$work/base1.log")
(( blind == 0 )) || fail "$blind non-zero Twists reached r1's base after its odometry stopped"
read -r _ x y _ < <(grep "^final" "$work/base2.log")
awk -v x="$x" -v y="$y" 'BEGIN { exit !(x > -1.7 && x < -1.3 && y > -0.2 && y < 0.2) }' ||
  fail "r2's base ended at ($x, $y) in its odometry, not within 0.2 m of (-1.5, 0), the consumer"
echo "ros2_failover: r1's odometry stopped, t1 re-formed on r2, whose base ended at ($x, $y) (the consumer, in its frame)"
