#!/usr/bin/env bash
# Box pushing with the auction over DDS, one process per robot and the simulator as its own,
# from the one command `comutar sim <scenario> --processes` (the simulator's process is the
# scenario's auctioneer and starts a `comutar robot --sim-bridge` per robot). Two cases, the
# same outcome: the left push ends up done by the two-robot coalition right/export_data ->
# left/import_data -> left/push_box, whose box pose flows between the robot processes, and the
# box reaches its goal; the run's figures are drawn from what the simulator's process saw.
#   fig4:  the left robot has no laser (Fig. 4): the auction forms that coalition at once.
#   fault: the left robot's laser halts at 8 s (Fig. 6): its robot declares the silent producer
#          failed, reports it, and the re-auction forms that coalition.
# Usage: box_push_distributed.sh <comutar executable> <scenario dir> <domain id> fig4|fault
set -euo pipefail
comutar=$1
dir=$2
domain=$3
case=$4
source "$(dirname "$0")/prologue.sh"
test_prologue push
if [[ "$case" == fig4 ]]; then scenario=fig4.json; else scenario=fault.json; fi

"$comutar" sim "$dir/$scenario" --processes -d "$domain" -w 20 --speed 1.25 -o "$work/out" > "$work/sim.log" 2>&1 ||
  fail "the run failed"
cat "$work/sim.log" "$work/out/left.log" "$work/out/right.log"
cp "$work/out/left.log" "$work/left.log"
cp "$work/out/right.log" "$work/right.log"
for f in trajectories.png actions.png availability.png progress.png trajectory.csv progress.csv; do
  [[ -s "$work/out/$f" ]] || fail "no $f from the distributed run"
done
grep -q "one process per robot" "$work/sim.log" || fail "not a distributed run"
grep -q "auction push_right (push-box): won by right/push_box" "$work/sim.log" || fail "push_right not won by right"
if [[ "$case" == fault ]]; then
  grep -q "fault: left's laser halts" "$work/sim.log" || fail "the fault was not injected"
  grep -Eq "task push_left: left/(laser|detect_box) .*failed; the coalition re-forms" "$work/sim.log" ||
    fail "the halted laser's chain was not declared failed"
fi
fig4_coalition "$work/sim.log"
grep -q "task push_left .*in the coalition of left/push_box, started" "$work/right.log" ||
  fail "the right robot did not start its members of the left push"
grep -q "\[sim\] all tasks completed" "$work/sim.log" || fail "not every task completed"
box_at_goal "$work/sim.log"
echo "box_push_distributed ($case): the coalition was formed over DDS and pushed the box to ($box)"
