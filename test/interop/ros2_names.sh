#!/usr/bin/env bash
# Names that break ROS 2's rules never reach the wire: `comutar validate` refuses them with their
# JSON path, and `comutar robot --devices ros2` refuses a namespace that is not a ROS 2 one,
# before it joins the domain. Options that only a ROS 2 body has are refused without one.
# Usage: ros2_names.sh <comutar> <good manifest> <domain>
set -euo pipefail
comutar=$1
good=$2
domain=$3
source "$(dirname "$0")/../integration/prologue.sh"
test_prologue ros2_names

cat > "$work/bad.json" <<'JSON'
{"id": "robot-1", "plugins": ["comutar_localize"],
 "actions": [{"name": "loc__a", "action": "localize"}, {"name": "2nd", "action": "localize"}]}
JSON
if "$comutar" validate "$work/bad.json" > "$work/validate.log" 2>&1; then fail "validate took robot-1"; fi
for want in "bad.json: /id: robot id 'robot-1': '-' is not allowed in a ROS 2 name" \
            "bad.json: /actions/0/name: action instance name 'loc__a': a ROS 2 name must not contain \"__\"" \
            "bad.json: /actions/1/name: action instance name '2nd': a ROS 2 name must not start with a digit"; do
  grep -qF "$want" "$work/validate.log" || fail "validate did not say: $want"
done
if "$comutar" robot "$good" --devices ros2 --namespace "fleet/r-1" -d "$domain" -w 1 > "$work/ns.log" 2>&1; then
  fail "a robot ran in namespace fleet/r-1"
fi
grep -qF "error: namespace 'fleet/r-1': token 'r-1': '-' is not allowed in a ROS 2 name" "$work/ns.log" ||
  fail "unclear error for a bad namespace: $(cat "$work/ns.log")"
grep -q "DDS participant" "$work/ns.log" && fail "the robot joined the domain before refusing its namespace"
if "$comutar" robot "$good" --use-sim-time -d "$domain" -w 1 > "$work/sim.log" 2>&1; then
  fail "--use-sim-time was taken without --devices ros2"
fi
grep -qF "error: --namespace and --use-sim-time are for --devices ros2" "$work/sim.log" || fail "unclear error: $(cat "$work/sim.log")"
echo "ros2_names: robot-1, loc__a, 2nd and fleet/r-1 refused with their paths"
