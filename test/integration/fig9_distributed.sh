#!/usr/bin/env bash
# Fig. 9 one process per robot: runs (a), (b), (c) from the one command `comutar sim ...
# --processes`. Every task completes in each run, multitasking (b) beats sequential (a), and
# give-up and re-auction (c) beats (a). Slow (about 100 s): labelled so.
# Usage: fig9_distributed.sh <comutar executable> <scenario dir> <domain id>
set -euo pipefail
comutar=$1
dir=$2
domain=$3
source "$(dirname "$0")/prologue.sh"
test_prologue fig9
"$comutar" sim "$dir/run_a.json" "$dir/run_b.json" "$dir/run_c.json" --processes --speed 4 -d "$domain" -w 20 \
  -o "$work/out" --no-images > "$work/run.log" 2>&1 || fail "the runs failed"
grep -E "^== |all tasks completed|not every task" "$work/run.log"
totals=$(grep "all tasks completed: total" "$work/run.log" | sed 's/.*total \([0-9.]*\) s.*/\1/' | tr '\n' ' ')
read -r a b c <<< "$totals"
[[ -n "${c:-}" ]] || fail "not every run completed all its tasks"
awk -v a="$a" -v b="$b" -v c="$c" 'BEGIN { exit !(b < a && c < a) }' || fail "totals a=$a b=$b c=$c out of order"
echo "fig9 one process per robot: (a) $a s, (b) $b s, (c) $c s"
