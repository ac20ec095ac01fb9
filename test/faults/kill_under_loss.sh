#!/usr/bin/env bash
# A holder killed mid-task under packet loss (issue #16): `comutar sim kill.json --processes
# --transport udp` in a network namespace dropping LOSS % of UDP datagrams; r1 wins the
# transport, its process is SIGKILLed 4 s (wall) later, r2 must be awarded what remains and
# complete it. Prints the re-allocation time: from the kill to r2's award (wall clock), and how
# the supervisor noticed.
# Usage: kill_under_loss.sh <comutar> <scenario dir> <loss %> <domain> [speed]
# Exit 77 (skipped) when not root or the namespace tools are missing.
set -euo pipefail
comutar=$1
dir=$2
loss=$3
domain=$4
speed=${5:-2}
here=$(cd "$(dirname "$0")" && pwd)
if [[ "${KILL_UNDER_LOSS_INNER:-}" == 1 ]]; then  # inside the namespace
  "$comutar" sim "$dir/kill.json" --processes --transport udp --speed "$speed" -d "$domain" -o "$OUT" --no-images \
    > "$OUT/sim.log" 2>&1 &
  sim=$!
  for _ in $(seq 600); do grep -q "auction transport (transport): won by r1" "$OUT/sim.log" && break; sleep 0.1; done
  pid=$(sed -n 's/.*started robot r1 (pid \([0-9]*\),.*/\1/p' "$OUT/sim.log")
  if grep -q "won by r1" "$OUT/sim.log" && [[ -n "$pid" ]]; then
    sleep 4
    kill -9 "$pid"
    killed=$(date +%s.%N)
    for _ in $(seq 3000); do grep -q "auction transport (transport): won by r2" "$OUT/sim.log" && break; sleep 0.02; done
    awk -v now="$(date +%s.%N)" -v k="$killed" 'BEGIN { print now - k }' > "$OUT/reallocated_after"
  fi
  wait "$sim"
  exit $?
fi
source "$here/../integration/prologue.sh"
test_prologue kill_under_loss
mkdir -p "$work/out"
set +e
OUT="$work/out" KILL_UNDER_LOSS_INNER=1 "$here/lossy_netns.sh" "$loss" bash "$0" "$comutar" "$dir" "$loss" "$domain" "$speed" \
  > "$work/run.log" 2>&1
rc=$?
set -e
((rc == 77)) && { cat "$work/run.log"; exit 77; }
log="$work/out/sim.log"
grep -q "auction transport (transport): won by r1" "$log" || fail "r1 did not win the transport"
grep -q "the process of robot r1 ended on its own (killed by signal 9)" "$log" || fail "r1 was not killed"
((rc == 0)) || fail "the run failed (exit $rc)"
grep -q "\[sim\] task transport: completed at .* by r2" "$log" || fail "r2 did not complete the transport"
wall=$(cat "$work/out/reallocated_after" 2>/dev/null || echo "?")
how=$(grep -m1 -Eo "task transport: r1 (is gone|has not reported for [0-9]+ s)" "$log" || echo "?")
dropped=$(grep -o '[0-9]* datagrams dropped' "$work/run.log" | awk '{print $1}' || true)
printf "kill at %s %% UDP loss: r2 awarded the transport %.2f s (wall) after r1 was SIGKILLed (%s); %s datagram(s) dropped\n" \
  "$loss" "$wall" "$how" "${dropped:-0}"
