#!/usr/bin/env bash
# `comutar fleet` hosts many robots in one process on one DDS participant (docs/fleet.md): each is
# its own robot on the domain (`comutar robots` lists them), a robot of another process joins
# them, the command-line auctioneer gives a transport to the fleet's robot nearest to it, which
# starts it; when the fleet ends, its robots leave and the other stays. A fleet that does not fit
# its world, two robots with one id, a secured fleet without its robots' identities and a missing manifest are clear
# errors.
# Usage: fleet.sh <comutar executable> <scenario dir> <domain id>
set -euo pipefail
comutar=$1
dir=$2
domain=$3
source "$(dirname "$0")/prologue.sh"
test_prologue fleet

expect_error 1 room.log "no free place for robot 'r1_17' in world 'empty' on a grid of 5 m (16 spots)" \
  "a fleet larger than its world" -- "$comutar" fleet "$dir/r1.json" --copies 20 --spacing 5 -d "$domain" -t 1
expect_error 1 twice.log "robot id 'r1' is in the fleet twice" "one id twice" -- \
  "$comutar" fleet "$dir/r1.json" "$dir/r1.json" -d "$domain" -t 1
expect_error 1 secure.log "robot 'r1': .*(a secured fleet takes each robot's identity from $work/nobody/<robot id>)" \
  "a secured fleet without its robots' identities" -- \
  env COMUTAR_SECURITY="$work/nobody" "$comutar" fleet "$dir/r1.json" -d "$domain" -t 1
expect_error 2 missing.log "does not exist" "a missing manifest" -- "$comutar" fleet "$work/none.json" -d "$domain" -t 1
echo "fleet: bad inputs refused"

"$comutar" fleet "$dir/r1.json" --copies 4 --world "$dir/world.json" --spacing 2 -d "$domain" -t 60 > "$work/fleet.log" 2>&1 &
fleet=$!
pids+=($fleet)
"$comutar" robot "$dir/r2.json" --world "$dir/world.json" --pose 6 4 0 -d "$domain" -t 60 > "$work/r2.log" 2>&1 &
pids+=($!)
wait_for "$work/fleet.log" "4 robots (r1_1 r1_2 r1_3 r1_4) on DDS participant 'fleet'" 20 || fail "the fleet did not start"
"$comutar" robots -d "$domain" -w 3 > "$work/robots.log" 2>&1 || fail "comutar robots failed"
for r in r1_1 r1_2 r1_3 r1_4 r2; do grep -q "^$r (comutar" "$work/robots.log" || fail "$r is not on the domain"; done
grep -q "^5 robot(s) on domain $domain" "$work/robots.log" || fail "not five robots on the domain"
echo "fleet: four hosted robots and one of its own process on the domain"

# On a 2 m grid over [-8, 8] x [-6, 6], r1_1 starts at (-7, -5): a transport there is its.
"$comutar" announce transport --id t1 -p producer_x=-7 -p producer_y=-4.5 -p consumer_x=0 -p consumer_y=0 -p trips=1 \
  --robots 5 -d "$domain" -w 10 > "$work/announce.log" 2>&1 || fail "the transport was not allocated"
grep -q "won by r1_1/transport, coalition r1_1/localize r1_1/transport" "$work/announce.log" || fail "r1_1 did not win"
wait_for "$work/fleet.log" "\[r1_1 t=[0-9.]*\] task t1 .*in the coalition of r1_1/transport, started" 10 || fail "r1_1 did not start t1"
echo "fleet: r1_1 won the transport and started it"

kill -TERM "$fleet"
wait "$fleet" || fail "the fleet did not end cleanly on SIGTERM"
grep -q "\[fleet t=[0-9.]*\] stopped" "$work/fleet.log" || fail "the fleet did not say it stopped"
"$comutar" robots -d "$domain" -w 3 > "$work/after.log" 2>&1 || fail "comutar robots failed after the fleet"
grep -q "^1 robot(s) on domain $domain" "$work/after.log" || fail "the fleet's robots did not leave"
grep -q "^r2 (comutar" "$work/after.log" || fail "r2 left with the fleet"
echo "fleet: its robots left with it; r2 stayed"
