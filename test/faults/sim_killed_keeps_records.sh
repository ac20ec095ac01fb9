#!/usr/bin/env bash
# A run killed outright (issue #16): `comutar sim --processes` and everything it started,
# SIGKILLed together (a crash, a power cut) about 12 s in. It has no chance to write anything at
# the end, so what it recorded must already be on disk: trajectory.csv and progress.csv, written
# every 5 s of wall clock as the run goes, with rows well past the start.
# Usage: sim_killed_keeps_records.sh <comutar executable> <scenario dir> <domain id>
set -euo pipefail
comutar=$1
dir=$2
domain=$3
source "$(dirname "$0")/../integration/prologue.sh"
test_prologue sim_killed_keeps_records

setsid "$comutar" sim "$dir/fleet3.json" --processes --speed 2 -d "$domain" -w 20 -o "$work/out" --no-images \
  > "$work/sim.log" 2>&1 &
sim=$!
pids+=($sim)
wait_for "$work/sim.log" "auction transport_a (transport): won by" 30 || fail "transport_a was not allocated"
sleep 12  # of a run of about 50 s
kill -9 -- "-$sim"  # its process group: the simulator, its dispatcher and robots
set +e
wait "$sim"
set -e
for f in trajectory.csv progress.csv; do [ -s "$work/out/$f" ] || fail "$f was not written as the run went"; done
last=$(tail -1 "$work/out/trajectory.csv" | cut -d, -f1)
awk -v t="$last" 'BEGIN { exit !(t >= 10) }' || fail "trajectory.csv stops at t=$last: not kept as the run went"
rows=$(($(wc -l < "$work/out/progress.csv") - 1))
((rows > 0)) || fail "progress.csv has no rows"
echo "sim killed: the records written as it went survive, trajectory.csv to t=${last}, progress.csv ${rows} row(s)"
