#!/usr/bin/env bash
# Bids see where each robot is, embedded and one process per robot: in scenarios/nearest, robot
# sw waits at (-4, -4) and robot ne at (4, 4), neither running its pose producer; each corner's
# transport must go to the robot already in that corner (a bid blind to the pose ties, and the
# tie sent each robot across the yard). Across processes a robot must not bid before its body's
# devices are attached.
# Usage: nearest.sh <comutar executable> <scenario dir> <domain id>
set -euo pipefail
comutar=$1
dir=$2
domain=$3
source "$(dirname "$0")/prologue.sh"
test_prologue nearest

check() {  # <log> <mode>
  grep -q "auction sw_corner (transport): won by sw/transport" "$1" || fail "$2: the south-west task did not go to sw"
  grep -q "auction ne_corner (transport): won by ne/transport" "$1" || fail "$2: the north-east task did not go to ne"
  grep -q "all tasks completed" "$1" || fail "$2: not every task completed"
  if grep -q "no robot on the market" "$1"; then fail "$2: an auction ran before the robots were on the market"; fi
}
"$comutar" sim "$dir/scenario.json" --no-images -o "$work/embedded" > "$work/embedded.log" 2>&1 || fail "the embedded run failed"
check "$work/embedded.log" embedded
"$comutar" sim "$dir/scenario.json" --processes --speed 4 -d "$domain" -w 20 -o "$work/processes" --no-images \
  > "$work/processes.log" 2>&1 || fail "the run across processes failed"
check "$work/processes.log" "across processes"
# Across processes the tasks are a dispatcher process's: each of their steps is in its store.
grep -q "\[sim\] started the dispatcher (pid [0-9]*, store $work/processes/tasks.db" "$work/processes.log" ||
  fail "the run did not start a dispatcher"
python3 - "$work/processes/tasks.db" <<'PY' || fail "the dispatcher's store is not the run's"
import sqlite3, sys
db = sqlite3.connect(sys.argv[1])
tasks = dict(db.execute("select id, state from tasks"))
assert tasks == {"sw_corner": "completed", "ne_corner": "completed"}, tasks
steps = [w for (w,) in db.execute("select what from transitions where task_id = 'sw_corner' order by seq")]
assert steps[0] == "submitted" and "allocated" in steps and steps[-1] == "completed", steps
PY
cat "$work/embedded.log" "$work/processes.log"
echo "nearest: each corner's task went to the robot in that corner, embedded and across processes (through a dispatcher)"
