#!/usr/bin/env bash
# `comutar dispatcher --expect ROBOTS`: nothing is announced until those robots are heard on the
# market, or --expect-wait has passed; then it says which it never heard (issue #16: under
# packet loss a fleet started together was auctioned to whichever robot discovery brought first).
# Usage: dispatcher_expect.sh <comutar executable> <domain id>
set -euo pipefail
comutar=$1
domain=$2
source "$(dirname "$0")/prologue.sh"
test_prologue dispatcher_expect

start=$(date +%s.%N)
"$comutar" dispatcher --store "$work/tasks.db" -d "$domain" --expect ghost,phantom --expect-wait 4 > "$work/d.log" 2>&1 &
pids+=($!)
wait_for "$work/d.log" "supervising" 15 || fail "it never started supervising"
took=$(awk -v s="$start" -v n="$(date +%s.%N)" 'BEGIN { printf "%.1f", n - s }')
awk -v t="$took" 'BEGIN { exit !(t >= 4) }' || fail "it supervised after ${took} s, before --expect-wait (4 s)"
grep -q "supervising 0 robot(s); expected and not heard after [0-9.]* s: ghost, phantom" "$work/d.log" ||
  fail "it does not say which robots it never heard: $(cat "$work/d.log")"
echo "dispatcher --expect: waited ${took} s; $(grep -o 'supervising.*' "$work/d.log")"
