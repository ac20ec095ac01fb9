#!/usr/bin/env bash
# Each robot `comutar fleet` hosts is a ROS 2 node of its own (docs/fleet.md), read as `ros2 node
# list` reads the graph: ros_discovery_info, decoded by another vendor (Cyclone DDS).
#   - Three copies of one robot: one participant publishes the nodes /fleet (the endpoints its
#     robots share) and /r1_1, /r1_2, /r1_3, each with the writers of its own (its presence, its
#     sensor databases), as many for each copy.
#   - Two robots whose bodies are a simulator's (--sim-bridge): each robot's node holds its
#     device path, the readers of /<robot>/odom, /<robot>/scan and /map (and of the data its
#     actions take from other robots).
# Usage: ros2_fleet_nodes.sh <comutar> <ros2_base> <transport_survey dir> <box_push dir> <domain>
set -euo pipefail
comutar=$1
base=$2
survey=$3
push=$4
domain=$5
source "$(dirname "$0")/../integration/prologue.sh"
test_prologue ros2_fleet_nodes

"$comutar" fleet "$survey/r1.json" --copies 3 -d "$domain" -t 30 > "$work/fleet.log" 2>&1 &
fleet=$!
pids+=($fleet)
wait_for "$work/fleet.log" "3 robots (r1_1 r1_2 r1_3) on DDS" 15 || fail "the fleet did not start"
"$base" nodes "$domain" nobody 4 > "$work/nodes.log" 2>&1 || true  # every sample heard in 4 s
sample=$(tail -4 "$work/nodes.log")  # the newest: the participant's four nodes
grep -Eq "^node / fleet readers [1-9][0-9]* writers [1-9][0-9]*$" <<< "$sample" || fail "no node /fleet in: $sample"
for node in r1_1 r1_2 r1_3; do
  grep -Eq "^node / $node readers 0 writers [1-9][0-9]*$" <<< "$sample" || fail "no node /$node with writers of its own in: $sample"
done
r1=$(grep "^node / r1_1 " <<< "$sample" | cut -d' ' -f4-)
r3=$(grep "^node / r1_3 " <<< "$sample" | cut -d' ' -f4-)
[ "$r1" = "$r3" ] || fail "r1_1 ($r1) and r1_3 ($r3), copies of one manifest, do not have the same endpoints"
kill -TERM "$fleet"
wait "$fleet" || fail "the fleet did not end cleanly"
echo "ros2_fleet_nodes: /fleet, /r1_1, /r1_2 and /r1_3 on one participant, each robot with its own writers ($r3)"

"$comutar" sim-server "$push/fig4.json" -d "$domain" --speed 1 -t 20 > "$work/sim.log" 2>&1 &
pids+=($!)
"$comutar" fleet "$push/blind.json" "$push/right.json" --sim-bridge --world "$push/world.json" -d "$domain" -w 10 -t 15 \
  > "$work/bridge.log" 2>&1 &
pids+=($!)
wait_for "$work/bridge.log" "every robot's body is attached" 15 || fail "the bridged fleet did not attach its bodies"
"$base" nodes "$domain" right 10 > "$work/bridge_nodes.log" 2>&1 || fail "right is not a ROS 2 node with readers and writers"
for node in left right; do  # three device readers, and more once its actions read other robots' data
  awk -v n="$node" '$1 == "node" && $3 == n && $5 >= 3 && $7 >= 1 { ok = 1 } END { exit !ok }' "$work/bridge_nodes.log" ||
    fail "/$node does not hold its three device readers (odom, scan, map): $(tail -3 "$work/bridge_nodes.log")"
done
echo "ros2_fleet_nodes: with bodies over ROS 2, /left and /right each read their odom, scan and map"
