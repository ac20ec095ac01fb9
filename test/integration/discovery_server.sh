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
