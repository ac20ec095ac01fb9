#!/usr/bin/env bash
# A distributed experiment under packet loss (issue #16): `comutar sim SCENARIO --processes
# --transport udp` in a network namespace that drops LOSS % of the UDP datagrams (lossy_netns.sh);
# every task must complete, and the drop rule must have dropped datagrams (a run that bypassed it,
# on shared memory, proves nothing). Prints one line: loss, mission time, awards, drops.
# Usage: lossy_mission.sh <comutar> <scenario.json> <loss %> <domain> [more sim options...]
# Exit 77 (skipped) when not root or the namespace tools are missing.
set -euo pipefail
comutar=$1
scenario=$2
loss=$3
domain=$4
shift 4
here=$(dirname "$0")
source "$here/../integration/prologue.sh"
test_prologue lossy_mission
set +e
"$here/lossy_netns.sh" "$loss" "$comutar" sim "$scenario" --processes --transport udp -d "$domain" \
  -o "$work/out" --no-images "$@" > "$work/sim.log" 2>&1
rc=$?
set -e
((rc == 77)) && { cat "$work/sim.log"; exit 77; }
cp "$work/sim.log" "$work/out/sim.log" 2>/dev/null || true
((rc == 0)) || fail "$(basename "$scenario") at $loss % loss: exit $rc ($(grep -m1 '^error:' "$work/sim.log" || echo 'no error line'))"
grep -q "lossy_netns: .* datagrams dropped" "$work/sim.log" || ((loss == 0)) || fail "no drop count"
dropped=$(grep -o '[0-9]* datagrams dropped' "$work/sim.log" | awk '{print $1}' || true)
((loss == 0)) || ((dropped > 0)) || fail "the drop rule dropped nothing: the run did not go over UDP"
mission=$(grep -o 'all tasks completed: total [0-9.]*' "$work/sim.log" | awk '{print $5}' | tail -1 || true)
awards=$(grep -c "won by" "$work/sim.log" || true)
echo "$(basename "$scenario") at ${loss} % UDP loss: every task completed, mission ${mission:-?} s, ${awards} award(s), ${dropped:-0} datagram(s) dropped"
