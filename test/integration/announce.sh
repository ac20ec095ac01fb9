#!/usr/bin/env bash
# `comutar announce` is an auctioneer on the command line: it auctions one task to the robots on
# a domain and prints the outcome. A robot process (its own simulator) wins a transport and
# starts it; a malformed parameter and an empty domain are clear errors.
# Usage: announce.sh <comutar executable> <scenario dir> <domain id>
set -euo pipefail
comutar=$1
dir=$2
domain=$3
work=$(mktemp -d "${TMPDIR:-/tmp}/comutar_announce.XXXXXX")
pids=()
trap 'kill "${pids[@]}" 2>/dev/null || true; rm -rf "$work"' EXIT
fail() { echo "FAIL: $*"; cat "$work"/*.log; exit 1; }

if "$comutar" announce transport -p trips -d "$domain" > "$work/bad.log" 2>&1; then fail "a malformed parameter was accepted"; fi
grep -q "parameter 'trips' is not name=value" "$work/bad.log" || fail "unclear error for a malformed parameter"
if "$comutar" announce transport -d "$domain" -w 1 > "$work/empty.log" 2>&1; then fail "an auction without robots succeeded"; fi
grep -q "no robot on domain $domain" "$work/empty.log" || fail "unclear error on an empty domain"

"$comutar" robot "$dir/r1.json" --world "$dir/world.json" --pose -5 0 0 -d "$domain" -t 30 > "$work/r1.log" 2>&1 &
pids+=($!)
"$comutar" announce transport --id t1 -p producer_x=-5 -p producer_y=0 -p consumer_x=5 -p consumer_y=0 -p trips=1 \
  -d "$domain" -w 10 > "$work/announce.log" 2>&1 || fail "the transport was not allocated"
cat "$work/announce.log"
grep -q "won by r1/transport, coalition r1/localize r1/transport" "$work/announce.log" || fail "r1 did not win"
for _ in $(seq 50); do grep -q "task t1 .*started" "$work/r1.log" && break; sleep 0.1; done
grep -q "task t1 .*in the coalition of r1/transport, started" "$work/r1.log" || fail "r1 did not start the task"
echo "announce: r1 won and started the transport"
