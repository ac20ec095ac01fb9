#!/usr/bin/env bash
# Issue #17's "10^6-member sequences raised r1's RSS from 56 to 410 MB, never released": a hostile
# Cyclone DDS peer sends a robot announcements, demands and queries of 10^6 members each (several
# MB per sample), past every wire limit (dds/wire_limits.cpp). The robot's readers refuse them
# before anything decodes them: its memory stays where it was, nothing of them reaches the
# framework, and the robot still wins an auction afterwards.
# Usage: oversize_refused.sh <comutar> <cyclone_peer> <robot manifest> <domain>
set -euo pipefail
comutar=$1
peer=$2
manifest=$3
domain=$4
source "$(dirname "$0")/../integration/prologue.sh"
test_prologue oversize

rss_kb() { awk '/^VmRSS:/ {print $2}' "/proc/$1/status"; }

"$comutar" robot "$manifest" -d "$domain" -t 80 > "$work/robot.log" 2>&1 &
robot=$!
pids+=($robot)
wait_for "$work/robot.log" "DDS participant" 10 || fail "the robot did not start"
sleep 1
before=$(rss_kb "$robot")
"$peer" oversize "$domain" 5 1000000 > "$work/peer.log" 2>&1 || fail "the samples were not sent: $(cat "$work/peer.log")"
kill -0 "$robot" 2>/dev/null || fail "the robot died"
after=$(rss_kb "$robot")
grown=$(( (after - before) / 1024 ))
echo "robot RSS ${before} kB before, ${after} kB after 15 samples of 10^6 members ($(cat "$work/peer.log"))"
(( grown < 32 )) || fail "the robot's memory grew by $grown MB"
! grep -qw big "$work/robot.log" || fail "an oversized sample reached the framework: $(grep -w big "$work/robot.log" | head -3)"
"$comutar" announce survey -d "$domain" --robots 1 -w 10 > "$work/announce.log" 2>&1 ||
  fail "the robot no longer takes part in auctions"
grep -q "won by r1/" "$work/announce.log" || fail "r1 did not win: $(cat "$work/announce.log")"
echo "oversize_refused: the robot refused every oversized sample, grew by $grown MB and still won an auction"
