#!/usr/bin/env bash
# Robots that come and go, one process per robot (`comutar sim come_and_go.json --processes`):
# robot 2's process starts at 10 s and takes part in the next auction; robot 1's process is
# stopped cleanly at 30 s mid-transport, and what remains of its task goes to robot 2, which
# completes it.
# Usage: come_and_go_distributed.sh <comutar executable> <scenario dir> <domain id>
set -euo pipefail
comutar=$1
dir=$2
domain=$3
source "$(dirname "$0")/prologue.sh"
test_prologue come_and_go
"$comutar" sim "$dir/come_and_go.json" --processes --speed 4 -d "$domain" -w 20 -o "$work/out" --no-images \
  > "$work/run.log" 2>&1 || fail "the run failed"
cat "$work/run.log"
grep -q "started robot r2" "$work/run.log" || fail "robot 2's process was not started when it joins"
grep -q "robot r1 leaves (stopped cleanly)" "$work/run.log" || fail "robot 1 was not stopped"
grep -q "task transport: r1 is gone" "$work/run.log" || fail "robot 1's leaving went unnoticed"
grep -q "auction transport (transport): won by r2/transport" "$work/run.log" || fail "robot 2 did not take the transport"
grep -q "task transport: completed at t=[0-9.]* by r2" "$work/run.log" || fail "robot 2 did not complete the transport"
grep -q "all tasks completed" "$work/run.log" || fail "not every task completed"
# The scenario's script runs in the robots' processes too, each step at its time.
grep -q "t=0.0 activate r1/localize: ok" "$work/out/r1.log" || fail "r1's process did not run the script's steps"
grep -q "activate r2/avoid: ok" "$work/out/r2.log" || fail "r2's process did not run the script's steps"
echo "come and go, one process per robot: r2 joined, r1 left, r2 completed the transport"
