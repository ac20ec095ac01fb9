#!/usr/bin/env bash
# The task service end to end, through the command line: `comutar dispatcher` with two robot
# processes (their own simulators). A task submitted with no dispatcher, a store that is not
# one, and bad tasks (a kind nobody has, an undeclared or mistyped parameter) are clear errors
# and store nothing. Three tasks are submitted; the dispatcher is killed (SIGKILL) while they
# run and restarted on the same store a few seconds later (a holder holds its task still
# meanwhile, and goes on once the new dispatcher confirms it): every task completes, and none
# starts twice. A damaged store is refused as clearly as a file that is not one. A task
# cancelled while it runs is withdrawn: its robot releases its actions and its ledger is empty.
# Usage: dispatcher.sh <comutar executable> <scenario dir> <domain id>
set -euo pipefail
comutar=$1
dir=$2
domain=$3
source "$(dirname "$0")/prologue.sh"
test_prologue dispatcher
store="$work/tasks.db"

# What a task list says, as "<id>=<state>" words, sorted.
states() { "$comutar" task list --json -d "$domain" -w 5 | python3 -c '
import json, sys
print(" ".join(sorted(t["id"] + "=" + t["state"] for t in json.load(sys.stdin))))'; }

# --- errors before anything runs ---
set +e
"$comutar" task submit transport -d "$domain" -w 1 > "$work/nobody.log" 2>&1
[ $? = 1 ] || fail "a submission with no dispatcher did not exit 1"
echo "these are notes, not a task store; they must survive a dispatcher pointed at them" > "$work/notes.txt"
cp "$work/notes.txt" "$work/notes.orig"
"$comutar" dispatcher --store "$work/notes.txt" -d "$domain" > "$work/notes.log" 2>&1
[ $? = 1 ] || fail "a text file was taken as a store"
python3 -c "import sqlite3; c = sqlite3.connect('$work/inventory.db'); c.execute('create table parts(name)'); c.commit()"
cp "$work/inventory.db" "$work/inventory.orig"
"$comutar" dispatcher --store "$work/inventory.db" -d "$domain" > "$work/inventory.log" 2>&1
[ $? = 1 ] || fail "another application's database was taken as a store"
# A real store, damaged on disk (a page overwritten): a clear error, not a crash.
timeout -s INT 4 "$comutar" dispatcher --store "$work/damaged.db" -d "$domain" > /dev/null 2>&1
python3 - "$work/damaged.db" <<'PY'
import sqlite3, sys
db = sqlite3.connect(sys.argv[1])
db.execute("insert into meta values('padding', ?)", ("x" * 20000,))
db.commit()
db.execute("pragma wal_checkpoint(truncate)")
db.close()
data = bytearray(open(sys.argv[1], "rb").read())
for i in range(4096 + 64, min(len(data), 4 * 4096), 5):
    data[i] = 0xA5
open(sys.argv[1], "wb").write(data)
PY
cp "$work/damaged.db" "$work/damaged.orig"
"$comutar" dispatcher --store "$work/damaged.db" -d "$domain" > "$work/damaged.log" 2>&1
[ $? = 1 ] || fail "a damaged store was opened"
set -e
grep -q "corrupt\|malformed" "$work/damaged.log" || fail "unclear error for a damaged store"
cmp -s "$work/damaged.db" "$work/damaged.orig" || fail "the damaged store was written"
grep -q "no dispatcher answered on domain $domain" "$work/nobody.log" || fail "unclear error with no dispatcher"
grep -q "not a comutar task store" "$work/notes.log" || fail "unclear error for a text file"
grep -q "another application" "$work/inventory.log" || fail "unclear error for a foreign database"
cmp -s "$work/notes.txt" "$work/notes.orig" || fail "the text file was changed"
cmp -s "$work/inventory.db" "$work/inventory.orig" || fail "the foreign database was changed"
echo "dispatcher: no dispatcher, a text file, a foreign database and a damaged store are clear errors; nothing overwritten"

"$comutar" dispatcher --store "$store" -d "$domain" > "$work/dispatcher1.log" 2>&1 &
dispatcher=$!
pids+=($dispatcher)
"$comutar" robot "$dir/r1.json" --world "$dir/world.json" --pose -5 0 0 -d "$domain" -t 120 > "$work/r1.log" 2>&1 &
pids+=($!)
"$comutar" robot "$dir/r2.json" --world "$dir/world.json" --pose 5 0 0 -d "$domain" -t 120 > "$work/r2.log" 2>&1 &
pids+=($!)
for _ in $(seq 100); do [ "$("$comutar" robots -d "$domain" -w 1 2>/dev/null | head -1)" = "2 robot(s) on domain $domain" ] && break; done

# --- bad tasks: refused with their path, nothing stored ---
set +e
"$comutar" task submit transprot -d "$domain" -w 5 > "$work/kind.log" 2>&1
[ $? = 1 ] || fail "an unknown kind was stored"
"$comutar" task submit transport -p tripz=1 -d "$domain" -w 5 > "$work/param.log" 2>&1
[ $? = 1 ] || fail "an undeclared parameter was stored"
"$comutar" task submit transport -p trips=lots -d "$domain" -w 5 > "$work/type.log" 2>&1
[ $? = 1 ] || fail "a mistyped parameter was stored"
"$comutar" task submit transport -p trips -d "$domain" -w 5 > "$work/usage.log" 2>&1
[ $? = 2 ] || fail "a malformed -p is not a usage error"
set -e
grep -q "/kind: no robot on the domain accomplishes 'transprot'.*did you mean 'transport'" "$work/kind.log" ||
  fail "unclear error for an unknown kind"
grep -q "/params/tripz: .*did you mean 'trips'" "$work/param.log" || fail "unclear error for an undeclared parameter"
grep -q "/params/trips: " "$work/type.log" || fail "unclear error for a mistyped parameter"
grep -q "nothing stored" "$work/kind.log" || fail "the refusal does not say nothing was stored"
[ "$(states)" = "" ] || fail "a refused task is in the table: $(states)"
echo "dispatcher: bad tasks are refused with their JSON path; none stored"

# --- three tasks, the dispatcher killed mid-run and restarted on its store ---
# t1 and t3 are short hauls beside r1, t2 beside r2.
for i in 1 2 3; do
  x=-5 && [ "$i" = 2 ] && x=5
  id=$("$comutar" task submit transport --id "t$i" -p producer_x=$x -p producer_y="$i" -p consumer_x=$((x < 0 ? -3 : 3)) \
    -p consumer_y="$i" -p trips=1 -d "$domain" -w 5) || fail "t$i was not stored"
  [ "$id" = "t$i" ] || fail "submit printed '$id', not t$i"
done
wait_for "$work/dispatcher1.log" "task t1 running" 20 || fail "t1 never ran"
kill -9 "$dispatcher"
echo "dispatcher: killed while running: $(grep -c 'completed:' "$work/dispatcher1.log" || true) of 3 completed"
# Away for longer than its holder lease (2 s): a holder holds its task still, it does not drop it.
held_still() { cat "$work/r1.log" "$work/r2.log" | grep -q "task t[123] (.*): held still, the auctioneer has not acknowledged"; }
for _ in $(seq 60); do held_still && break; sleep 0.1; done
held_still || fail "no holder held its task still without its dispatcher: $(grep -h 'task t' "$work"/r[12].log | tail -4)"
"$comutar" dispatcher --store "$store" -d "$domain" > "$work/dispatcher2.log" 2>&1 &
pids+=($!)
wait_for "$work/dispatcher2.log" "resumed 3 task(s)" 10 || fail "the restarted dispatcher did not resume the store"
until=$((SECONDS + 60))  # wall seconds: each `states` is a `task list` of its own
while [ $SECONDS -lt $until ]; do [ "$(states)" = "t1=completed t2=completed t3=completed" ] && break; sleep 1; done
[ "$(states)" = "t1=completed t2=completed t3=completed" ] || fail "not every task completed after the restart: $(states)"
for i in 1 2 3; do
  n=$(cat "$work/r1.log" "$work/r2.log" | grep -c "task t$i (.*started" || true)
  [ "$n" = 1 ] || fail "t$i started $n times"
done
cat "$work/r1.log" "$work/r2.log" | grep -q "task t[123] (.*): goes on, its reports are acknowledged again" ||
  fail "a holder held still did not go on once the restarted dispatcher confirmed its task"
"$comutar" task show t1 --json -d "$domain" -w 5 > "$work/t1.json"
python3 - "$work/t1.json" <<'PY' || fail "t1's history is not its life"
import json, sys
t = json.load(open(sys.argv[1]))
steps = [s["what"] for s in t["history"]]
assert steps[0] == "submitted" and "allocated" in steps and steps[-1] == "completed", steps
assert t["coalition"] and t["progress"] == 1.0, t
PY
echo "dispatcher: killed and restarted, every task completed once ($(grep -o 't=[0-9.]* supervising [0-9].*' "$work/dispatcher2.log"))"

# --- cancel: the robot lets go of everything ---
"$comutar" task submit transport --id long -p producer_x=5 -p producer_y=-2 -p consumer_x=-5 -p consumer_y=-2 \
  -p trips=3 -d "$domain" -w 5 > /dev/null || fail "long was not stored"
wait_for "$work/dispatcher2.log" "task long running" 20 || fail "long never ran"
"$comutar" task cancel long -d "$domain" -w 5 > "$work/cancel.log" 2>&1 || fail "cancel failed"
wait_for "$work/r1.log" "task long (.*) withdrawn" 5 || wait_for "$work/r2.log" "task long (.*) withdrawn" 5 ||
  fail "no robot released long"
cat "$work/r1.log" "$work/r2.log" | grep "task long (.*) withdrawn" | grep -q "the ledger holds 0 demand holder(s)" ||
  fail "a ledger kept demands after the cancel"
# The table is read over DDS: the robot may hear the withdraw before `task list` hears the state.
for _ in $(seq 50); do [[ "$(states)" == *"long=cancelled"* ]] && break; sleep 0.1; done
[[ "$(states)" == *"long=cancelled"* ]] || fail "long is not cancelled: $(states)"
set +e
"$comutar" task cancel long -d "$domain" -w 5 > "$work/again.log" 2>&1
[ $? = 1 ] || fail "cancelling a cancelled task succeeded"
set -e
grep -q "is cancelled already" "$work/again.log" || fail "unclear error for a second cancel"
echo "dispatcher: a cancelled task is withdrawn and its robot's ledger is empty"
