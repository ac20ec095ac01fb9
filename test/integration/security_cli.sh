#!/usr/bin/env bash
# DDS Security from the command line (issue #17, item 1), with real certificates: a robot and a
# dispatcher with their identities allocate a task; a robot's identity announcing is refused by
# access control and the command says so; a participant without credentials sees no robot; an
# operator submits a task to a secured dispatcher; bad identities are refused with the reason; a
# revoked identity no longer starts.
# An independent Cyclone DDS peer without credentials decodes an unsecured robot's presence on the
# same domain, and not the secured one's.
# A whole run across processes under DDS Security: the simulator, its dispatcher and each robot
# with its own identity.
# Usage: security_cli.sh <comutar executable> <quick robots folder> <test plugins folder> <domain id> <cyclone_peer>
# (the run across processes uses <domain id> + 1)
#                        <scenarios/nearest>
set -euo pipefail
comutar=$1
robots=$2
plugins=$3
domain=$4
cyclone=$5
nearest=$6
source "$(dirname "$0")/prologue.sh"
test_prologue security_cli
fleet=$work/fleet

# Issuing: bad participants are errors (rc 1) that write nothing.
if "$comutar" security init "$fleet" -p q1 > "$work/bad1.log" 2>&1; then fail "a participant without a role was issued"; fi
grep -q "expected NAME:ROLE" "$work/bad1.log" || fail "no reason: $(cat "$work/bad1.log")"
if "$comutar" security init "$fleet" -p q1:king > "$work/bad2.log" 2>&1; then fail "an unknown role was issued"; fi
grep -q "unknown role 'king'" "$work/bad2.log" || fail "no reason: $(cat "$work/bad2.log")"
[[ ! -e "$fleet/ca.key" ]] || fail "a CA was written for a refused command line"
"$comutar" security init "$fleet" -p q1:robot,dispatcher:dispatcher,watch:monitor,ops:operator > "$work/init.log" ||
  fail "security init failed"
for f in ca.pem q1/cert.pem q1/key.pem q1/permissions.p7s dispatcher/governance.p7s; do
  [[ -s "$fleet/$f" ]] || fail "$f not written"
done
openssl verify -CAfile "$fleet/ca.pem" "$fleet/q1/cert.pem" > /dev/null || fail "q1's certificate does not verify against the CA"

"$comutar" -P "$plugins" robot "$robots/q1.json" -d "$domain" -t 60 --security "$fleet/q1" > "$work/q1.log" 2>&1 &
pids+=($!)
wait_for "$work/q1.log" "DDS Security as 'q1'" 20 || fail "q1 did not start secured"

# The dispatcher's identity allocates.
"$comutar" announce quick -d "$domain" --robots 1 -w 10 --security "$fleet/dispatcher" > "$work/announce.log" 2>&1 ||
  fail "a secured announcement was not allocated"
grep -q "won by q1/" "$work/announce.log" || fail "q1 did not win: $(cat "$work/announce.log")"

# A robot's identity may not announce: access control refuses it, the command says so, rc 1.
if COMUTAR_SECURITY="$fleet/q1" "$comutar" announce quick -d "$domain" --robots 1 --window 0.5 > "$work/forged.log" 2>&1; then
  fail "a robot's identity announced"
fi
grep -q "access control refused: participant 'q1' (role robot.*may not write rt/comutar/auction/announce" "$work/forged.log" ||
  fail "the refusal is not said: $(cat "$work/forged.log")"

# A robot's body in another ROS 2 namespace: q1's identity does not name it, so the robot is
# refused before it joins, with the command that issues one that does. q9's names it: q9 gets as
# far as looking for its body's odometry there.
expect_error 1 ns_refused.log "may not write rt/warehouse/bot7/cmd_vel (its DDS Security permissions grant rt/q1/\*); issue it for that namespace: comutar security init DIR --participant q1:robot:/warehouse/bot7" \
  "a robot driving a body in a namespace its identity does not name" -- \
  "$comutar" -P "$plugins" robot "$robots/q1.json" --devices ros2 --namespace /warehouse/bot7 -d "$domain" -t 5 --security "$fleet/q1"
"$comutar" security init "$fleet" -p q9:robot:/warehouse/bot7 > /dev/null || fail "issuing q9 for its namespace failed"
sed 's/"q1"/"q9"/' "$robots/q1.json" > "$work/q9.json"
expect_error 1 ns_granted.log "no odometry on rt/warehouse/bot7/odom" "a robot whose identity names its body's namespace" -- \
  "$comutar" -P "$plugins" robot "$work/q9.json" -w 2 --devices ros2 --namespace /warehouse/bot7 -d "$domain" -t 5 --security "$fleet/q9"
grep -q "DDS Security as 'q9'" "$work/ns_granted.log" || fail "q9 did not start secured: $(cat "$work/ns_granted.log")"

# A monitor sees q1; a participant without credentials sees nobody.
# (6 s: under load, a secured participant's handshakes and discovery take seconds.)
"$comutar" robots -d "$domain" --security "$fleet/watch" -w 6 > "$work/watch.log" 2>&1 || fail "the monitor's robots failed"
grep -q "^q1 " "$work/watch.log" || fail "the monitor does not see q1: $(cat "$work/watch.log")"
"$comutar" robots -d "$domain" -w 3 > "$work/outsider.log" 2>&1 || fail "the outsider's robots failed"
grep -q "^0 robot(s)" "$work/outsider.log" || fail "an outsider saw robots: $(cat "$work/outsider.log")"

# An unsecured robot on the same domain: the Cyclone peer decodes its presence (the control) and
# not q1's; the secured monitor does not list it.
"$comutar" -P "$plugins" robot "$robots/q2.json" -d "$domain" -t 60 > "$work/q2.log" 2>&1 &
pids+=($!)
if [[ "$cyclone" != none ]]; then
  "$cyclone" presence "$domain" q2 15 > "$work/cyclone_q2.log" 2>&1 || fail "the Cyclone peer does not hear the unsecured q2"
  if "$cyclone" presence "$domain" q1 4 > "$work/cyclone_q1.log" 2>&1; then fail "the Cyclone peer decoded the secured q1's presence"; fi
else
  wait_for "$work/q2.log" "joined\|t=1" 15 || true
fi
"$comutar" robots -d "$domain" --security "$fleet/watch" > "$work/watch2.log" 2>&1 || fail "the monitor's robots failed"
if grep -q "^q2 " "$work/watch2.log"; then fail "the secured monitor lists the unauthenticated q2"; fi

# An operator submits a task to a secured dispatcher, which stores and allocates it.
"$comutar" dispatcher --store "$work/tasks.db" -d "$domain" --security "$fleet/dispatcher" > "$work/dispatcher.log" 2>&1 &
pids+=($!)
wait_for "$work/dispatcher.log" "on domain" 20 || fail "the dispatcher did not start"
"$comutar" task submit quick --id s1 -d "$domain" -w 20 --security "$fleet/ops" > "$work/submit.log" 2>&1 ||
  fail "the operator's submit failed: $(cat "$work/submit.log")"
wait_for "$work/dispatcher.log" "s1.*q1/" 30 || fail "the submitted task was not allocated to q1"
if "$comutar" task submit quick --id s2 -d "$domain" -w 5 --security "$fleet/watch" > "$work/monitor_submit.log" 2>&1; then
  fail "a monitor submitted a task"
fi
grep -q "may not write rt/comutar/tasks/request" "$work/monitor_submit.log" || fail "no reason: $(cat "$work/monitor_submit.log")"

# Identities that do not fit: rc 1 and the reason, nothing joins.
if "$comutar" -P "$plugins" robot "$robots/q1.json" -d "$domain" -t 2 --security "$fleet/watch" > "$work/wrong.log" 2>&1; then
  fail "a robot ran with another's certificate"
fi
grep -q "robot id 'q1' is not the name of the certificate" "$work/wrong.log" || fail "no reason: $(cat "$work/wrong.log")"
if "$comutar" robots -d "$domain" --security "$work/nowhere" > "$work/missing.log" 2>&1; then fail "a missing identity was used"; fi
grep -q "no such identity folder" "$work/missing.log" || fail "no reason: $(cat "$work/missing.log")"
# Revocation: unknown names are refused (rc 1, nothing written); a revoked identity no longer starts.
if "$comutar" security revoke "$fleet" nobody > "$work/revoke_bad.log" 2>&1; then fail "an unknown participant was revoked"; fi
grep -q "cannot revoke 'nobody'" "$work/revoke_bad.log" || fail "no reason: $(cat "$work/revoke_bad.log")"
[[ ! -e "$fleet/crl.pem" ]] || fail "a revocation list was written for a refused command line"
"$comutar" security revoke "$fleet" ops > "$work/revoke.log" 2>&1 || fail "revoking ops failed: $(cat "$work/revoke.log")"
grep -q "revoked ops (certificate serial" "$work/revoke.log" || fail "the revocation is not said: $(cat "$work/revoke.log")"
openssl crl -in "$fleet/crl.pem" -CAfile "$fleet/ca.pem" -noout 2> "$work/crl_verify.log" || fail "the list does not verify against the CA"
if "$comutar" robots -d "$domain" --security "$fleet/ops" > "$work/revoked.log" 2>&1; then fail "a revoked identity was used"; fi
grep -q "ops/cert.pem: revoked on" "$work/revoked.log" || fail "no reason: $(cat "$work/revoked.log")"
"$comutar" robots -d "$domain" --security "$fleet/watch" -w 3 > "$work/watch_after.log" 2>&1 || fail "the monitor failed after a revocation"
# One command, one process per robot, every one secured: each corner's task goes to its robot.
for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
wait 2>/dev/null || true
pids=()
"$comutar" security init "$fleet" -p sw:robot,ne:robot,sim:simulator > /dev/null || fail "issuing the run's identities failed"
if "$comutar" sim "$nearest/scenario.json" --security "$fleet/sim" -o "$work/embedded" > "$work/embedded.log" 2>&1; then
  fail "an embedded run took --security"
fi
grep -q "security is DDS Security for the processes of --processes" "$work/embedded.log" || fail "no reason: $(cat "$work/embedded.log")"
# On the next domain: the unsecured q2 and Cyclone peer of the steps above may still be in this one's
# discovery (their leases), and a secured fleet started among them was not always fully matched
# within the run's 30 s (docs/security.md, "Known problem").
"$comutar" sim "$nearest/scenario.json" --processes --speed 4 -d "$((domain + 1))" -w 20 -o "$work/run" --no-images \
  --security "$fleet/sim" > "$work/run.log" 2>&1 || fail "the secured run across processes failed"
grep -q "task sw_corner: completed at t=[0-9.]* by sw," "$work/run.log" || fail "the south-west task was not done by sw"
grep -q "task ne_corner: completed at t=[0-9.]* by ne," "$work/run.log" || fail "the north-east task was not done by ne"
grep -q "all tasks completed" "$work/run.log" || fail "not every task completed under DDS Security"
grep -q "DDS Security as 'sw' (robot" "$work/run/sw.log" || fail "robot sw did not run secured"
if grep -q "topic not found in allow rule" "$work/run.log" "$work/run/"*.log; then fail "a process wrote outside its role"; fi
echo "security: q1 allocated under DDS Security; a robot's announce refused by access control; outsiders saw nothing; an operator's task allocated; a secured run across processes completed"
