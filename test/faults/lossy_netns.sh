#!/usr/bin/env bash
# Runs a command in a network namespace of its own whose loopback drops LOSS % of the UDP
# datagrams it receives (nftables, `numgen random`), then removes the namespace and prints what
# was dropped. The namespace has only `lo`: nothing leaves the machine, and the command's DDS
# traffic must use UDP (`--transport udp`: shared memory would bypass the drop rule).
#   test/faults/lossy_netns.sh LOSS COMMAND [ARG...]
# Exit: the command's; 77 (a skip for ctest) when this is not root or ip/nft are missing.
set -uo pipefail
[[ $# -ge 2 ]] || { echo "usage: $0 LOSS_PERCENT COMMAND [ARG...]" >&2; exit 2; }
loss=$1; shift
[[ "$loss" =~ ^[0-9]+$ ]] && ((loss <= 100)) || { echo "lossy_netns: loss '$loss' is not a percentage 0..100" >&2; exit 2; }
if [[ $(id -u) -ne 0 ]]; then echo "lossy_netns: SKIP: needs root (network namespaces, nftables)"; exit 77; fi
for tool in ip nft; do
  command -v "$tool" >/dev/null || { echo "lossy_netns: SKIP: '$tool' not installed (cmake/install-deps.sh installs it)"; exit 77; }
done
ns="comutar_loss_$$"
ip netns add "$ns" || { echo "lossy_netns: SKIP: cannot create a network namespace here"; exit 77; }
cleanup() { ip netns delete "$ns" 2>/dev/null; }
trap cleanup EXIT
trap 'exit 143' TERM
trap 'exit 130' INT
ip -n "$ns" link set lo up
# Multicast on lo: Fast DDS discovers its peers through 239.255.0.1.
ip -n "$ns" route add 239.0.0.0/8 dev lo 2>/dev/null || true
if ((loss > 0)); then
  ip netns exec "$ns" nft -f - <<NFT || { echo "lossy_netns: nft refused the drop rule" >&2; exit 1; }
table inet comutar_loss {
chain in {
type filter hook input priority 0;
meta l4proto udp numgen random mod 100 < $loss counter drop
}
}
NFT
fi
ip netns exec "$ns" "$@" &
child=$!
trap 'kill -TERM $child 2>/dev/null; wait $child; exit 143' TERM
trap 'kill -INT $child 2>/dev/null; wait $child; exit 130' INT
wait $child
rc=$?
if ((loss > 0)); then
  dropped=$(ip netns exec "$ns" nft list table inet comutar_loss 2>/dev/null | grep -o 'packets [0-9]*' | awk '{print $2}')
  echo "lossy_netns: ${loss} % UDP loss: ${dropped:-?} datagrams dropped"
fi
exit $rc
