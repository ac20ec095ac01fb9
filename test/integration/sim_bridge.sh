#!/usr/bin/env bash
# The simulator as its own process (the distributed mode's bridge): `comutar sim-server` runs
# the box-pushing world; two robot processes with --sim-bridge read their lasers and odometry
# over DDS and send velocity commands back, and together push the 5 kg box 3 m to its goal.
# A robot started with --sim-bridge and no simulator on the domain fails with a clear error.
# Usage: sim_bridge.sh <comutar executable> <scenario dir> <domain id>
set -euo pipefail
comutar=$1
dir=$2
domain=$3
source "$(dirname "$0")/prologue.sh"
test_prologue bridge

if "$comutar" robot "$dir/left.json" --sim-bridge -d "$domain" -w 1 -t 5 > "$work/lonely.log" 2>&1; then
  fail "a bridged robot without a simulator must not run"
fi
grep -q "no simulator publishes rt/sim/left/odom" "$work/lonely.log" || fail "unclear error without a simulator"

"$comutar" sim-server "$dir/scenario.json" -d "$domain" --speed 1.25 -t 30 > "$work/sim.log" 2>&1 &
pids+=($!)
for side in left right; do
  "$comutar" robot "$dir/$side.json" --sim-bridge --world "$dir/world.json" -a push_box -d "$domain" -w 10 -t 28 \
    > "$work/$side.log" 2>&1 &
  pids+=($!)
done
wait "${pids[@]}"
cat "$work/sim.log" "$work/left.log" "$work/right.log"
grep -q "robot right joined" "$work/left.log" || fail "left did not discover right"
box=$(grep "\[sim\] box big at" "$work/sim.log" | sed 's/.*at (\([-0-9.]*\), \([-0-9.]*\), \([-0-9.]*\) rad).*/\1 \2 \3/')
[[ -n "$box" ]] || fail "the simulator did not report the box"
read -r x y theta <<< "$box"
awk -v x="$x" -v y="$y" -v t="$theta" 'BEGIN { exit !(x > 2.9 && x < 3.1 && y > -0.1 && y < 0.1 && t > -0.0873 && t < 0.0873) }' ||
  fail "box at ($x, $y, $theta), not within 0.1 m and 5 degrees of (3, 0, 0)"
echo "sim_bridge: three processes pushed the box to ($x, $y, $theta)"
