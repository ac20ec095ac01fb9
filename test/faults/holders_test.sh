#!/usr/bin/env bash
# holders.awk, the two-holders check of random_faults.sh, on logs written here: it must flag two
# robots holding a task at once, and must not flag a holder that died, or let the task go after a
# pause, before its successor started, nor a coalition member.
# Usage: holders_test.sh
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
source "$here/../integration/prologue.sh"
test_prologue holders_test
check() { awk -v tol=0.1 -f "$here/holders.awk" "$work/sim.log" "$work/r1.log" "$work/r2.log"; }
started() { echo "[$1 t=$2] task transport ($3): in the coalition of $4/transport, started"; }

# r1 holds round b1.1 until its withdraw at t=20; r2 holds b1.3 from t=16.1: 3.9 s of two holders.
echo "[sim] all tasks completed: total 40.0 s" > "$work/sim.log"
{ started r1 0.1 dispatcher/b1.1 r1; echo "[r1 t=20] task transport (dispatcher/b1.1) withdrawn by dispatcher: released transport"; } > "$work/r1.log"
started r2 16.1 dispatcher/b1.3 r2 > "$work/r2.log"
if out=$(check); then fail "two holders not flagged: $out"; fi
grep -q "TWO HOLDERS: transport held by r1 (dispatcher/b1.1) and r2 (dispatcher/b1.3) from t=16.10 to t=20.00" <<< "$out" ||
  fail "the overlap is not named: $out"

# r1 killed at t=12.5 (the simulator's line), restarted; r2 from t=16.1: one holder at a time.
{ echo "[sim t=12.5] the process of robot r1 ended on its own (killed by signal 9); it restarts at t=16.5"
  echo "[sim] all tasks completed: total 40.0 s"; } > "$work/sim.log"
{ started r1 0.1 dispatcher/b1.1 r1; echo "[r1 t=0] DDS participant 'r1' on domain 1"; } > "$work/r1.log"
out=$(check) || fail "a killed holder flagged: $out"
grep -q "holding: transport r1 dispatcher/b1.1 from t=0.10 to t=12.50" <<< "$out" || fail "the kill does not end r1's holding: $out"

# r1 cut off from t=13: held still at t=14.5 (its lease lapsed), withdrawn at t=20 once it hears
# the dispatcher again; r2 from t=16.1: one holder at a time. Had r1 gone on at t=15, two.
held="[r1 t=14.5] task transport (dispatcher/b1.1): held still, the auctioneer has not acknowledged its reports for 2 s, its lease"
withdrawn="[r1 t=20] task transport (dispatcher/b1.1) withdrawn by dispatcher: released transport"
{ started r1 0.1 dispatcher/b1.1 r1; echo "$held"; echo "$withdrawn"; } > "$work/r1.log"
started r2 16.1 dispatcher/b1.3 r2 > "$work/r2.log"
out=$(check) || fail "a holder held still flagged: $out"
grep -q "holding: transport r1 dispatcher/b1.1 from t=0.10 to t=14.50" <<< "$out" || fail "holding still does not end r1's run: $out"
{ started r1 0.1 dispatcher/b1.1 r1; echo "$held"
  echo "[r1 t=15] task transport (dispatcher/b1.1): goes on, its reports are acknowledged again"; echo "$withdrawn"; } > "$work/r1.log"
if out=$(check); then fail "a holder that went on beside its successor not flagged: $out"; fi
grep -q "TWO HOLDERS: transport held by r1 (dispatcher/b1.1) and r2 (dispatcher/b1.3) from t=16.10 to t=20.00" <<< "$out" ||
  fail "the overlap after going on is not named: $out"

# r1 paused from t=12: it lets go at t=20, saying since when it had not run; a member is no holder.
echo "[sim] all tasks completed: total 40.0 s" > "$work/sim.log"
{ started r1 0.1 dispatcher/b1.1 r1
  echo "[r1 t=20] task transport (dispatcher/b1.1): let go, this process did not run for 4.0 s since t=12.00, past its lease of 2 s"
} > "$work/r1.log"
{ started r2 16.1 dispatcher/b1.3 r2; started r2 16.1 dispatcher/b1.3 r1; } > "$work/r2.log"
out=$(check) || fail "a holder that let go flagged: $out"
grep -q "2 holding(s), 0 overlap" <<< "$out" || fail "a member counted as a holder: $out"
# r1 paused from t=15.6; resumed, it takes the withdraw sent meanwhile (stamped t=20.05, its clock
# not yet caught up) before it says its gap: it held the task until 15.6, not 20.05.
echo "[sim] all tasks completed: total 40.0 s" > "$work/sim.log"
{ started r1 0.1 dispatcher/b1.1 r1
  echo "[r1 t=20.05] task transport (dispatcher/b1.1) withdrawn by dispatcher: released transport"
  echo "[r1 t=26.45] this process did not run for 5.4 s since t=15.60 (paused, or starved of the processor)"
} > "$work/r1.log"
started r2 19.55 dispatcher/b1.3 r2 > "$work/r2.log"
out=$(check) || fail "a withdraw taken on resuming flagged: $out"
grep -q "holding: transport r1 dispatcher/b1.1 from t=0.10 to t=15.60" <<< "$out" || fail "the pause does not end r1's holding: $out"
# ...but a withdraw taken while running, after the other robot started, is two holders.
{ started r1 0.1 dispatcher/b1.1 r1
  echo "[r1 t=20.05] task transport (dispatcher/b1.1) withdrawn by dispatcher: released transport"
  echo "[r1 t=26.45] this process did not run for 2.4 s since t=21.60 (paused, or starved of the processor)"
} > "$work/r1.log"
if out=$(check); then fail "a late withdraw not flagged: $out"; fi
echo "holders.awk: flags two holders, not a killed or paused one that had stopped, nor a member"
