#!/usr/bin/env bash
# A holder cut off from its dispatcher only (issue #16, fencing): `comutar sim kill.json
# --processes --transport udp` in a network namespace of its own; r1 wins the transport, and 3 s
# (wall) later nftables drops every datagram between r1's process and the dispatcher's (their
# UDP ports, read with `ss`) and every discovery multicast either sends, while r1 still talks to
# the simulator and r2. The dispatcher takes r1 as gone and awards r2 what remains; r1 must hold
# still before r2 starts (its lease lapsed), and no task may have two running holders
# (holders.awk, from the robots' own logs) nor r1 move while it holds still (its trajectory).
# 4 s after r2's award the partition heals: r1 must hear the withdraw and let go, and r2
# complete the transport.
# With EXPECT_TWO_HOLDERS=1 (and --holder-lease 0 in ARGS) it asserts the opposite: without
# fencing the cut-off r1 drives on beside r2, the fault this test reproduces.
# Usage: partition.sh <comutar> <scenario dir> <domain> [extra `comutar sim` args...]
# Exit 77 (skipped) when not root or the namespace tools are missing.
set -euo pipefail
comutar=$1
dir=$2
domain=$3
shift 3
here=$(cd "$(dirname "$0")" && pwd)
# The UDP ports process $1 alone has bound: not the discovery multicast port every participant
# shares, nor a socket its parent's Fast DDS left open across exec (shared by several pids).
ports_of() {
  ss -uanpH | grep "pid=$1," | awk 'gsub(/pid=/, "&") == 1 { n = split($4, a, ":"); print a[n] }' |
    grep -vx "$((7400 + 250 * domain))" | sort -un | paste -sd, -
}
if [[ "${PARTITION_INNER:-}" == 1 ]]; then  # inside the namespace
  "$comutar" sim "$dir/kill.json" --processes --transport udp --speed 1 -d "$domain" -o "$OUT" --no-images "$@" \
    > "$OUT/sim.log" 2>&1 &
  sim=$!
  for _ in $(seq 600); do grep -q "auction transport (transport): won by r1" "$OUT/sim.log" && break; sleep 0.1; done
  grep -q "won by r1" "$OUT/sim.log" || { wait "$sim"; exit 3; }
  r1=$(sed -n 's/.*started robot r1 (pid \([0-9]*\),.*/\1/p' "$OUT/sim.log")
  dispatcher=$(sed -n 's/.*started the dispatcher (pid \([0-9]*\),.*/\1/p' "$OUT/sim.log")
  sleep 3
  r1_ports=$(ports_of "$r1")
  dispatcher_ports=$(ports_of "$dispatcher")
  echo "r1 (pid $r1) ports $r1_ports; dispatcher (pid $dispatcher) ports $dispatcher_ports" > "$OUT/ports"
  [[ -n "$r1_ports" && -n "$dispatcher_ports" ]] || { kill "$sim"; wait "$sim"; exit 4; }
  nft -f - <<NFT
table inet comutar_cut {
chain out {
type filter hook output priority 0;
udp sport { $r1_ports } udp dport { $dispatcher_ports } counter drop
udp sport { $dispatcher_ports } udp dport { $r1_ports } counter drop
ip daddr 239.0.0.0/8 udp sport { $r1_ports, $dispatcher_ports } counter drop
}
}
NFT
  cut=$(date +%s.%N)
  echo "$cut" > "$OUT/cut_at"
  for _ in $(seq 300); do
    if [[ ! -f "$OUT/held_after" ]] && grep -q "task transport (.*): held still" "$OUT/r1.log"; then
      awk -v now="$(date +%s.%N)" -v c="$cut" 'BEGIN { printf "%.2f", now - c }' > "$OUT/held_after"
    fi
    if grep -q "auction transport (transport): won by r2" "$OUT/sim.log"; then
      awk -v now="$(date +%s.%N)" -v c="$cut" 'BEGIN { printf "%.2f", now - c }' > "$OUT/awarded_after"
      break
    fi
    sleep 0.05
  done
  sleep 4
  nft list table inet comutar_cut > "$OUT/dropped" 2>&1 || true
  nft delete table inet comutar_cut
  date +%s.%N > "$OUT/healed_at"
  wait "$sim"
  exit $?
fi
source "$here/../integration/prologue.sh"
test_prologue partition
mkdir -p "$work/out"
set +e
OUT="$work/out" PARTITION_INNER=1 "$here/lossy_netns.sh" 0 bash "$0" "$comutar" "$dir" "$domain" "$@" > "$work/run.log" 2>&1
rc=$?
set -e
((rc == 77)) && { cat "$work/run.log"; exit 77; }
out=$work/out
log=$out/sim.log
grep -q "auction transport (transport): won by r1" "$log" || fail "r1 did not win the transport"
[[ -f "$out/cut_at" ]] || fail "the partition was not made (exit $rc): $(cat "$out/ports" 2>/dev/null)"
dropped=$(grep -o 'packets [0-9]*' "$out/dropped" | awk '{ s += $2 } END { print s + 0 }')
((dropped > 0)) || fail "the partition dropped nothing: $(cat "$out/dropped")"
grep -q "auction transport (transport): won by r2" "$log" || fail "the dispatcher did not award r2 while r1 was cut off"
holders=$(awk -v tol=0.1 -f "$here/holders.awk" "$log" "$out/r1.log" "$out/r2.log") && two=0 || two=1
if [[ "${EXPECT_TWO_HOLDERS:-}" == 1 ]]; then
  ((two == 1)) || fail "without fencing, r1 cut off did not run the task beside r2: $holders"
  two_line=$(grep -m1 'TWO HOLDERS' <<< "$holders")
  read -r lo hi < <(sed -n 's/.*from t=\([0-9.]*\) to t=\([0-9.]*\)$/\1 \2/p' <<< "$two_line")
  drove=$(awk -F, -v lo="$lo" -v hi="$hi" '$2 == "r1" && $1 >= lo && $1 <= hi {
    if (n++) d += sqrt(($3 - x)^2 + ($4 - y)^2); x = $3; y = $4 } END { printf "%.2f", d }' "$out/trajectory.csv")
  echo "partition without fencing: $two_line; r1 drove $drove m meanwhile"
  exit 0
fi
((rc == 0)) || fail "the run failed (exit $rc)"
((two == 0)) || fail "two running holders: $holders"
held=$(grep -m1 "task transport (.*): held still" "$out/r1.log") || fail "r1 cut off did not hold the transport still"
grep -q "task transport (.*) withdrawn by" "$out/r1.log" || fail "r1 did not let go once the partition healed"
grep -q "\[sim\] task transport: completed at .* by r2" "$log" || fail "r2 did not complete the transport"
# r1 stands still from the line it held still on, once it has braked (1 s), until the end: it
# has no other task.
held_t=$(sed -n 's/^\[r1 t=\([0-9.]*\)\].*/\1/p' <<< "$held")
moved=$(awk -F, -v from="$held_t" '$2 == "r1" && $1 >= from + 1.0 {
  if (!n++) { x = $3; y = $4 } d = sqrt(($3 - x)^2 + ($4 - y)^2); if (d > m) m = d } END { printf "%.3f", m }' "$out/trajectory.csv")
awk -v m="$moved" 'BEGIN { exit !(m < 0.02) }' ||
  fail "r1 moved $moved m while it held the transport still: $(awk -F, -v t="$held_t" '$2 == "r1" && $1 >= t - 0.3 && $1 <= t + 1.5' "$out/trajectory.csv")"
printf "partition: r1 held the transport still %s s (wall) after the cut, r2 was awarded it %s s after, r1 moved %s m meanwhile; %s datagram(s) dropped\n" \
  "$(cat "$out/held_after" 2>/dev/null || echo '?')" "$(cat "$out/awarded_after" 2>/dev/null || echo '?')" "$moved" "$dropped"
