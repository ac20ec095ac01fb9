#!/usr/bin/env bash
# `comutar announce` is an auctioneer on the command line: it auctions one task (or a file's
# tasks, in one joint round) to the robots on a domain and prints the outcome. A robot process
# (its own simulator) wins a transport and starts it; a second robot takes one of two tasks
# announced together while the first is busy; a malformed parameter, a malformed tasks file, no
# task at all, an empty domain and fewer robots than asked for are clear errors.
# Usage: announce.sh <comutar executable> <scenario dir> <domain id>
set -euo pipefail
comutar=$1
dir=$2
domain=$3
source "$(dirname "$0")/prologue.sh"
test_prologue announce

if "$comutar" announce transport -p trips -d "$domain" > "$work/bad.log" 2>&1; then fail "a malformed parameter was accepted"; fi
grep -q "parameter 'trips' is not name=value" "$work/bad.log" || fail "unclear error for a malformed parameter"
if "$comutar" announce transport -d "$domain" -w 1 > "$work/empty.log" 2>&1; then fail "an auction without robots succeeded"; fi
set +e
"$comutar" announce -d "$domain" > "$work/none.log" 2>&1
[ $? = 2 ] || fail "an announcement without a task is not a usage error"
echo '{"tasks": [{"id": "x"}]}' > "$work/bad_tasks.json"
"$comutar" announce --tasks "$work/bad_tasks.json" -d "$domain" > "$work/bad_tasks.log" 2>&1
[ $? = 1 ] || fail "a malformed tasks file is not an input error (exit 1)"
set -e
grep -q "give a task kind or --tasks FILE" "$work/none.log" || fail "unclear error without a task"
grep -q "is not a valid tasks file" "$work/bad_tasks.log" || fail "unclear error for a malformed tasks file"
grep -q "kind" "$work/bad_tasks.log" || fail "the tasks file's error does not say what is missing"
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
# (3 s: under load, a new participant may take over a second to discover r1 at all.)
if "$comutar" announce transport --robots 3 -d "$domain" -w 3 > "$work/few.log" 2>&1; then fail "announced without the robots asked for"; fi
grep -q "1 of 3 robot(s) on domain $domain" "$work/few.log" || fail "unclear error when robots are missing"

# Two tasks from a file, in one joint round: r2 joins; r1 still runs t1, so r2 takes one of
# them and the other is not allocated (exit 1).
"$comutar" robot "$dir/r2.json" --world "$dir/world.json" --pose 5 0 0 -d "$domain" -t 30 > "$work/r2.log" 2>&1 &
pids+=($!)
cat > "$work/tasks.json" <<'JSON'
{"tasks": [
  {"id": "t2", "kind": "transport", "params": {"producer_x": 5, "producer_y": 2, "consumer_x": -5, "consumer_y": 2, "trips": 1}},
  {"id": "t3", "kind": "transport", "params": {"producer_x": 5, "producer_y": -2, "consumer_x": -5, "consumer_y": -2, "trips": 1}}
]}
JSON
set +e
"$comutar" announce --tasks "$work/tasks.json" --robots 2 -d "$domain" -w 10 > "$work/joint.log" 2>&1
code=$?
set -e
cat "$work/joint.log"
[ "$code" = 1 ] || fail "a joint round with a task left over exited $code"
grep -q "2 tasks in one joint round to 2 robot(s)" "$work/joint.log" || fail "not one joint round"
[ "$(grep -c ': won by r2/transport' "$work/joint.log")" = 1 ] || fail "r2 did not take exactly one task"
[ "$(grep -c ': not allocated' "$work/joint.log")" = 1 ] || fail "the other task was not left over"
grep -q "no bid: r1: transport is active" "$work/joint.log" || fail "r1, busy, did not say why it did not bid"
echo "announce: a joint round of two tasks gave r2 one of them"
