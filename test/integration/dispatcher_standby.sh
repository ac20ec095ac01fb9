#!/usr/bin/env bash
# A hot standby dispatcher: alpha is active, beta (its own store) follows alpha's task table.
# Twenty tasks are submitted to two robot processes (test/data/quick) and alpha is killed
# (SIGKILL) while they run: beta takes over within two leases, re-attaches the running tasks,
# and every task completes, none twice. alpha restarted on its store stays a standby (one
# active at a time), and its store follows beta's table (a task submitted to beta is in it).
# With no dispatcher at all, a robot finishes what it was awarded, and the restarted
# dispatcher learns it from the robot's reports.
# Usage: dispatcher_standby.sh <comutar executable> <quick robots dir> <test plugin dir> <domain id>
set -euo pipefail
comutar=$1
dir=$2
plugins=$3
domain=$4
source "$(dirname "$0")/prologue.sh"
test_prologue dispatcher_standby

states() { "$comutar" task list --json -d "$domain" | python3 -c '
import json, sys
t = json.load(sys.stdin)
print(sum(x["state"] == "completed" for x in t), len(t), " ".join(sorted({x["dispatcher"] for x in t})))'; }

"$comutar" dispatcher --store "$work/alpha.db" --id alpha -d "$domain" > "$work/alpha.log" 2>&1 &
alpha=$!
pids+=($alpha)
wait_for "$work/alpha.log" "alpha.* is active" 10 || fail "alpha did not become active"
"$comutar" dispatcher --store "$work/beta.db" --id beta -d "$domain" > "$work/beta.log" 2>&1 &
beta=$!
pids+=($beta)
for r in q1 q2; do
  "$comutar" -P "$plugins" robot "$dir/$r.json" -d "$domain" -t 300 > "$work/$r.log" 2>&1 &
  pids+=($!)
done
for i in $(seq -w 1 20); do
  "$comutar" task submit quick --id "s$i" -p ticks=30 -d "$domain" > /dev/null || fail "s$i was not stored"
done
wait_for "$work/alpha.log" "task s0[1-8] completed" 30 || fail "alpha completed nothing"
kill -9 "$alpha"
killed=$(date +%s.%N)
wait_for "$work/beta.log" "beta.* is active" 10 || fail "beta did not take over"
took=$(python3 -c "print(f'{$(date +%s.%N) - $killed:.1f}')")
echo "dispatcher_standby: beta active ${took} s after alpha was killed (lease 1 s)"
until=$((SECONDS + 60))
while [ $SECONDS -lt $until ]; do [ "$(states)" = "20 20 beta" ] && break; sleep 1; done
[ "$(states)" = "20 20 beta" ] || fail "after the takeover: completed, total, dispatchers = $(states)"
for i in $(seq -w 1 20); do
  n=$(cat "$work/q1.log" "$work/q2.log" | grep -c "task s$i (.*started" || true)
  [ "$n" = 1 ] || fail "s$i started $n times"
done
echo "dispatcher_standby: every task completed once, under beta"

"$comutar" dispatcher --store "$work/alpha.db" --id alpha -d "$domain" > "$work/alpha2.log" 2>&1 &
alpha=$!
pids+=($alpha)
"$comutar" task submit quick --id after -p ticks=3 -d "$domain" > /dev/null || fail "no dispatcher took a task after alpha came back"
for _ in $(seq 30); do [ "$(states)" = "21 21 beta" ] && break; sleep 0.5; done
[ "$(states)" = "21 21 beta" ] || fail "with alpha back: $(states)"
sleep 1
if grep -q " is active" "$work/alpha2.log"; then fail "alpha, back, became active beside beta"; fi
kill "$alpha"
for _ in $(seq 50); do kill -0 "$alpha" 2>/dev/null || break; sleep 0.1; done
grep -q "stopped; every task and step is in" "$work/alpha2.log" || fail "alpha did not stop cleanly"
python3 - "$work/alpha.db" <<'PY' || fail "alpha's store did not follow beta's table"
import sqlite3, sys
rows = dict(sqlite3.connect(sys.argv[1]).execute("select id, state from tasks").fetchall())
assert len(rows) == 21 and rows["after"] == "completed", rows
PY
echo "dispatcher_standby: alpha, restarted, stays a standby and its store follows beta's table"

# No dispatcher at all: a robot finishes what it was awarded, and the dispatcher that comes
# back learns the outcome from its reports (the task is not run again).
"$comutar" task submit quick --id lonely -p ticks=60 -d "$domain" > /dev/null || fail "lonely was not stored"
wait_for "$work/beta.log" "task lonely running" 10 || fail "lonely never ran"
kill -9 "$beta"
sleep 4  # 60 ticks at 20 Hz: done meanwhile, with no dispatcher on the domain
"$comutar" dispatcher --store "$work/beta.db" --id beta -d "$domain" > "$work/beta2.log" 2>&1 &
pids+=($!)
wait_for "$work/beta2.log" "task lonely completed" 15 || fail "the dispatcher back did not learn that lonely completed"
n=$(cat "$work/q1.log" "$work/q2.log" | grep -c "task lonely (.*started" || true)
[ "$n" = 1 ] || fail "lonely started $n times"
grep -q "task lonely allocated" "$work/beta2.log" && fail "lonely was allocated again"
echo "dispatcher_standby: with no dispatcher a robot finished its task; the one back learned it"
