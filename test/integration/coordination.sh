#!/usr/bin/env bash
# Coordination across processes (paper §III-D, Fig. 5): r2's relay_data demands a share of r1's
# bandwidth and keeps r1 within link range of the base. r1 and r2 are separate `comutar robot`
# processes; `comutar announce` auctions the relay task. r1 admits r2's demands into its own
# ledger; when r2's process is killed, r1 drops them and says why.
# Usage: coordination.sh <comutar executable> <scenario dir> <domain id>
set -euo pipefail
comutar=$1
dir=$2
domain=$3
source "$(dirname "$0")/prologue.sh"
test_prologue coordination

"$comutar" robot "$dir/r1.json" -d "$domain" -t 60 > "$work/r1.log" 2>&1 &
pids+=($!)
"$comutar" robot "$dir/r2.json" -d "$domain" -t 60 > "$work/r2.log" 2>&1 &
r2=$!
pids+=($r2)
"$comutar" announce relay-data --id report -d "$domain" -w 10 > "$work/announce.log" 2>&1 ||
  fail "the relay was not allocated"
cat "$work/announce.log"
grep -q "won by r2/report" "$work/announce.log" || fail "r2 did not win the relay"
wait_for "$work/r1.log" "r1 admitted r2/report's demands" 5 || fail "r1 did not admit r2's demands"
wait_for "$work/r2.log" "task report .*started" 5 || fail "r2 did not start the relay"
echo "coordination: r1 holds r2/report's demands on its bandwidth and position"

kill -9 "$r2"
wait_for "$work/r1.log" "r1 dropped r2/report's demands: r2 left the domain" 15 ||
  fail "r1 kept the demands of a dead robot"
grep "dropped" "$work/r1.log"
echo "coordination: r2 killed, r1 released its demands"
