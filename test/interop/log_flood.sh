#!/usr/bin/env bash
# A hostile peer floods a robot with 100 malformed queries, consumer name included (issue #17: 200
# of 1 MB grew r1's log by 71 MB). A 1 MB query is now past the topic's wire limit and refused
# unread (oversize_refused); these are of 4000 bytes, just under it (dds/wire_limits.cpp). The
# robot goes on, and logs each at a bounded length. (One every 50 ms; the robot must have logged
# at least 50 of them.)
# Usage: log_flood.sh <comutar> <cyclone_peer> <robot manifest> <domain>
set -euo pipefail
comutar=$1
peer=$2
manifest=$3
domain=$4
source "$(dirname "$0")/../integration/prologue.sh"
test_prologue log_flood

"$comutar" robot "$manifest" -d "$domain" -t 80 > "$work/robot.log" 2>&1 &
robot=$!
pids+=($robot)
wait_for "$work/robot.log" "DDS participant" 10 || fail "the robot did not start"
"$peer" queries "$domain" 100 2000 > "$work/peer.log" 2>&1 || fail "the flood was not sent: $(cat "$work/peer.log")"
for _ in $(seq 50); do [[ $(grep -c "ignoring query flood/" "$work/robot.log") -ge 50 ]] && sleep 1 && break; sleep 0.2; done
ignored=$(grep -c "ignoring query flood/" "$work/robot.log" || true)
(( ignored >= 50 )) || fail "only $ignored of the malformed queries were logged as ignored"
size=$(stat -c %s "$work/robot.log")
(( size < 100000 )) || fail "the robot's log grew to $size bytes for 100 malformed queries"
grep -q "bytes in all)" "$work/robot.log" || fail "the long fields were not clipped"
kill -0 "$robot" || fail "the robot died under the flood"
echo "log_flood: $ignored malformed 4 KB queries ignored, the log is $size bytes"
