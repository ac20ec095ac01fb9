#!/usr/bin/env bash
# Presence that heals (issue #16): a robot process paused past its liveliness lease (SIGSTOP
# until the other saw it go, and 1 s more; the lease is 2 s, the participant's 6 s) leaves the other robot's view of the market, and
# once resumed it is back in it, without announcing itself again; the paused robot goes on
# running rather than exiting.
# Usage: presence_heals.sh <comutar executable> <quick robots dir> <test plugin dir> <domain id>
set -euo pipefail
comutar=$1
dir=$2
plugins=$3
domain=$4
source "$(dirname "$0")/prologue.sh"
test_prologue presence_heals

"$comutar" -P "$plugins" robot "$dir/q1.json" -d "$domain" -t 60 > "$work/q1.log" 2>&1 &
pids+=($!)
"$comutar" -P "$plugins" robot "$dir/q2.json" -d "$domain" -t 60 > "$work/q2.log" 2>&1 &
pids+=($!)
q2=$!
wait_for "$work/q1.log" "robot q2 joined" 20 || fail "q1 never saw q2"
kill -STOP "$q2"
wait_for "$work/q1.log" "robot q2 left" 6 || { kill -CONT "$q2"; fail "q1 did not notice q2's lapse"; }
sleep 1
kill -CONT "$q2"
for _ in $(seq 50); do [ "$(grep -c "robot q2 joined" "$work/q1.log")" -ge 2 ] && break; sleep 0.1; done
cat "$work/q1.log"
[ "$(grep -c "robot q2 joined" "$work/q1.log")" -ge 2 ] || fail "q2, alive again, is not back in q1's view"
# q2, paused, found q1 silent on resume: q1 is back in its view too.
for _ in $(seq 50); do [ "$(grep -c "robot q1 joined" "$work/q2.log")" -ge "$(grep -c "robot q1 left" "$work/q2.log")" ] && break; sleep 0.1; done
[ "$(grep -c "robot q1 joined" "$work/q2.log")" -ge "$(grep -c "robot q1 left" "$work/q2.log")" ] ||
  fail "q1 is not back in q2's view"
sleep 1
kill -0 "$q2" 2>/dev/null || fail "q2 exited on resume"
# A new participant's discovery can take over 3 s under load (ctest -j2): asked again, up to 3 times.
both=0
for _ in 1 2 3; do
  "$comutar" robots -d "$domain" -w 3 > "$work/robots.log" 2>&1 || true
  grep -q "^2 robot(s) on domain $domain" "$work/robots.log" && { both=1; break; }
done
[ "$both" = 1 ] || fail "not both robots on the domain"
echo "presence heals: $(grep "robot q2" "$work/q1.log" | tr '\n' ' ')"
