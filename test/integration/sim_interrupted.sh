#!/usr/bin/env bash
# `comutar sim --processes` stopped with SIGTERM mid-run ends as a run ends at its end: it says
# so, prints the summary, stops its dispatcher and robots (none is left running), writes its
# records, and exits 1 because the run did not finish. So does the embedded run.
# Usage: sim_interrupted.sh <comutar executable> <scenario dir> <domain id>
set -euo pipefail
comutar=$1
dir=$2
domain=$3
source "$(dirname "$0")/prologue.sh"
test_prologue sim_interrupted

"$comutar" sim "$dir/kill.json" --processes --speed 2 -d "$domain" -w 20 -o "$work/out" --no-images \
  > "$work/sim.log" 2>&1 &
pids+=($!)
sim=$!
wait_for "$work/sim.log" "auction transport (transport): won by" 30 || fail "the transport was not allocated"
children=$(sed -n 's/.*(pid \([0-9]*\)[,)].*/\1/p' "$work/sim.log" | tr '\n' ' ')
[[ -n "$children" ]] || fail "no child pids in the log"
sleep 1
kill -TERM "$sim"
set +e
timeout 20 tail --pid="$sim" -f /dev/null
wait "$sim"
code=$?
set -e
cat "$work/sim.log"
[ "$code" = 1 ] || fail "exit $code after SIGTERM, not 1"
grep -q "stopped by signal 15: the run ends here as it would at its end" "$work/sim.log" || fail "the stop was not said"
grep -q "\[sim\] task transport: not completed" "$work/sim.log" || fail "no summary"
grep -q "error: the run was stopped by signal 15 at t=[0-9.]*; what it recorded is in $work/out" "$work/sim.log" ||
  fail "the error does not say where the records are"
[ -s "$work/out/trajectory.csv" ] || fail "the records were not written"
for pid in $children; do
  if kill -0 "$pid" 2>/dev/null; then fail "child $pid still runs"; fi
done
# The embedded run too. It runs faster than a test could aim a signal at it: it is started with
# SIGTERM pending and blocked (perl, then exec), which it unblocks once it handles it.
set +e
perl -e 'use POSIX; sigprocmask(SIG_BLOCK, POSIX::SigSet->new(SIGTERM)); kill "TERM", $$; exec @ARGV or die' \
  "$comutar" sim "$dir/run_a.json" -o "$work/embedded" --no-images > "$work/embedded.log" 2>&1
code=$?
set -e
[ "$code" = 1 ] || fail "the embedded run: exit $code after SIGTERM, not 1"
grep -q "stopped by signal 15: the run ends here as it would at its end" "$work/embedded.log" || fail "embedded: the stop was not said"
grep -q "^task transport: not inserted" "$work/embedded.log" || fail "embedded: the summary claims tasks it never ran"
grep -q "^not every task completed" "$work/embedded.log" || fail "embedded: no summary"
[ -s "$work/embedded/trajectory.csv" ] || fail "embedded: the records were not written"
echo "sim interrupted: SIGTERM ends the run with its summary and records, children stopped ($children); the embedded run too"
