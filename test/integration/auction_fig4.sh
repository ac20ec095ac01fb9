#!/usr/bin/env bash
# The paper's Fig. 4 across processes: `comutar sim-server` runs the box-pushing world and, the
# scenario saying "allocation": "auction", announces its two push tasks over DDS. The left robot
# has no laser, so the left side's push can only be done by a two-robot coalition: the auction
# over DDS finds right/export_data -> left/import_data -> left/push_box, both robot processes
# start their members, the box pose flows between them on the data plane, and the box reaches
# its goal.
# Usage: auction_fig4.sh <comutar executable> <scenario dir> <domain id>
set -euo pipefail
comutar=$1
dir=$2
domain=$3
work=$(mktemp -d "${TMPDIR:-/tmp}/comutar_fig4.XXXXXX")
pids=()
trap 'kill "${pids[@]}" 2>/dev/null || true; rm -rf "$work"' EXIT
fail() { echo "FAIL: $*"; cat "$work"/*.log; exit 1; }

"$comutar" sim-server "$dir/fig4.json" -d "$domain" -w 20 --speed 1.25 -t 32 > "$work/sim.log" 2>&1 &
pids+=($!)
"$comutar" robot "$dir/blind.json" --sim-bridge --world "$dir/world.json" -d "$domain" -w 20 -t 30 > "$work/left.log" 2>&1 &
pids+=($!)
"$comutar" robot "$dir/right.json" --sim-bridge --world "$dir/world.json" -d "$domain" -w 20 -t 30 > "$work/right.log" 2>&1 &
pids+=($!)
wait "${pids[@]}"
cat "$work/sim.log" "$work/left.log" "$work/right.log"
grep -q "auction push_right (push-box): won by right/push_box" "$work/sim.log" || fail "push_right not won by right"
line=$(grep "auction push_left (push-box): won by" "$work/sim.log") || fail "push_left was not allocated"
for member in left/push_box left/import_data right/export_data right/detect_box right/laser; do
  [[ "$line" == *" $member"* ]] || fail "the coalition for push_left lacks $member: $line"
done
grep -q "task push_left .*in the coalition of left/push_box, started" "$work/right.log" ||
  fail "the right robot did not start its members of the left push"
grep -q "task push_left .*in the coalition of left/push_box, started" "$work/left.log" ||
  fail "the left robot did not start push_left"
box=$(grep "\[sim\] box big at" "$work/sim.log" | sed 's/.*at (\([-0-9.]*\), \([-0-9.]*\), \([-0-9.]*\) rad).*/\1 \2 \3/')
[[ -n "$box" ]] || fail "the simulator did not report the box"
read -r x y theta <<< "$box"
awk -v x="$x" -v y="$y" -v t="$theta" 'BEGIN { exit !(x > 2.9 && x < 3.1 && y > -0.1 && y < 0.1 && t > -0.0873 && t < 0.0873) }' ||
  fail "box at ($x, $y, $theta), not within 0.1 m and 5 degrees of (3, 0, 0)"
echo "auction_fig4: the two-robot coalition was formed over DDS and pushed the box to ($x, $y, $theta)"
