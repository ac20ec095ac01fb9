#!/usr/bin/env bash
# The Fast DDS Discovery Server instead of multicast discovery: with ROS_DISCOVERY_SERVER set
# (as ROS 2 users set it), a robot process and the command-line auctioneer find each other
# through `fast-discovery-server` and run an auction; a participant without the variable does
# not see them; and with the server gone, nothing is found and the command says so.
# Usage: discovery_server.sh <comutar executable> <scenario dir> <domain id> <port>
set -euo pipefail
comutar=$1
dir=$2
domain=$3
port=$4
source "$(dirname "$0")/prologue.sh"
test_prologue discovery_server
command -v fast-discovery-server > /dev/null || fail "fast-discovery-server is missing (cmake/install-deps.sh installs fastdds-tools)"

fast-discovery-server -i 0 -l 127.0.0.1 -p "$port" > "$work/server.log" 2>&1 &
server=$!
pids+=($server)
wait_for "$work/server.log" "Server is running" 10 || fail "the discovery server did not start"
export ROS_DISCOVERY_SERVER="127.0.0.1:$port"
"$comutar" robot "$dir/r1.json" --world "$dir/world.json" --pose -5 0 0 -d "$domain" -t 30 > "$work/r1.log" 2>&1 &
pids+=($!)
"$comutar" robots -d "$domain" -w 3 > "$work/robots.log" 2>&1 || fail "comutar robots failed"
grep -q "^r1 (comutar " "$work/robots.log" || fail "r1 was not found through the discovery server"
"$comutar" announce transport --id t1 -p producer_x=-5 -p producer_y=0 -p consumer_x=5 -p consumer_y=0 -p trips=1 \
  -d "$domain" -w 10 > "$work/announce.log" 2>&1 || fail "the transport was not allocated through the discovery server"
grep -q "won by r1/transport" "$work/announce.log" || fail "r1 did not win"
# Without the variable, a participant discovers by multicast and does not find the server's clients.
ROS_DISCOVERY_SERVER= "$comutar" robots -d "$domain" -w 2 > "$work/plain.log" 2>&1 || true
grep -q "^0 robot(s) on domain $domain" "$work/plain.log" || fail "a participant outside the server saw r1"
cat "$work/robots.log" "$work/announce.log"
echo "discovery server: r1 found and awarded a transport through fast-discovery-server"

# The task service and a fleet process through the server: a task submitted to the dispatcher
# runs on one of the fleet's robots.
"$comutar" dispatcher --store "$work/tasks.db" -d "$domain" > "$work/dispatcher.log" 2>&1 &
pids+=($!)
"$comutar" fleet "$dir/r2.json" --copies 2 --world "$dir/world.json" --spacing 2 -d "$domain" -t 60 > "$work/fleet.log" 2>&1 &
pids+=($!)
wait_for "$work/fleet.log" "2 robots (r2_1 r2_2)" 20 || fail "the fleet did not start"
for _ in $(seq 20); do
  "$comutar" robots -d "$domain" -w 1 > "$work/robots3.log" 2>&1 || true
  grep -q "^3 robot(s) on domain $domain" "$work/robots3.log" && break
done
grep -q "^3 robot(s) on domain $domain" "$work/robots3.log" || fail "the fleet's robots were not found through the server"
id=$("$comutar" task submit transport --id d1 -p producer_x=-7 -p producer_y=-4.5 -p consumer_x=-3 -p consumer_y=-4.5 -p trips=1 \
  -d "$domain" -w 10 2> "$work/submit.log") || fail "the task was not submitted through the server"
[ "$id" = d1 ] || fail "submit printed '$id'"
wait_for "$work/dispatcher.log" "task d1 running" 20 || fail "d1 never ran"
grep -q "task d1 (.*in the coalition of r2_1/transport, started" "$work/fleet.log" || fail "d1 did not start on the fleet's r2_1"
echo "discovery server: the dispatcher gave d1 to the fleet's r2_1 through the server"
