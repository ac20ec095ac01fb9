#!/usr/bin/env bash
# A holder killed mid-task under packet loss (issue #16): `comutar sim kill.json --processes
# --transport udp` in a network namespace dropping LOSS % of UDP datagrams; r1 wins the
# transport, its process is SIGKILLed 4 s (wall) later, r2 must be awarded what remains and
# complete it. Prints the re-allocation time: from the simulator reaping r1 to r2's award, in
# mission seconds and wall seconds.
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
killed=$(sed -n 's/^\[sim t=\([0-9.]*\)\] the process of robot r1 ended on its own.*/\1/p' "$log" | head -1)
awarded=$(sed -n 's/^\[dispatcher\] t=\([0-9.]*\) auction transport (transport): won by r2.*/\1/p' "$log" | head -1)
dropped=$(grep -o '[0-9]* datagrams dropped' "$work/run.log" | awk '{print $1}' || true)
awk -v k="$killed" -v a="$awarded" -v s="$speed" -v l="$loss" -v d="${dropped:-0}" 'BEGIN {
  printf "kill at %s %% UDP loss: r1 killed at t=%s, r2 awarded at t=%s: re-allocated in %.1f s mission, %.2f s wall; %s datagram(s) dropped\n",
         l, k, a, a - k, (a - k) / s, d }'
