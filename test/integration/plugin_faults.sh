#!/usr/bin/env bash
# A plugin that crashes, calls exit() or never returns from step() does not take its robot down
# silently (#17 item 4). test/data/faulty: f1's faulty_task wins a quick task and faults a few
# ticks in; ok1 can do the task too.
# - Embedded: the run ends saying which robot, instance and hook, with the signal's status, 70 for
#   exit(), _exit() and quick_exit(), 71 for a step() stuck past --step-timeout.
# - Across processes: f1's process says so in its log and ends; the simulator reports it; the task
#   goes to ok1, which completes it. A stuck f1 leaves the domain first: the dispatcher sees it go.
# - `comutar robot --restarts N`: the supervisor reports each fault, restarts the robot, and gives
#   up after N; a clean end, and SIGTERM, end it with status 0. A plugin's own exit_group system
#   call, status 0 but not through exit(), is a fault too.
# Usage: plugin_faults.sh <comutar executable> <test plugins folder> <faulty scenario dir> <domain id>
set -euo pipefail
comutar=$1
plugins=$2
dir=$3
domain=$4
source "$(dirname "$0")/prologue.sh"
test_prologue plugin_faults

# Each fault in its own copy of the scenario.
for fault in segv exit _exit quick_exit exit_group hang; do
  mkdir -p "$work/$fault"
  cp "$dir"/*.json "$work/$fault/"
  sed -i "s/\"fault\": \"segv\"/\"fault\": \"$fault\"/" "$work/$fault/f1.json"
done

embedded() {  # <fault> <expected status> <expected message>
  local rc=0
  timeout 30 "$comutar" -P "$plugins" --step-timeout 1 sim "$work/$1/scenario.json" --no-images -o "$work/$1/embedded" \
    > "$work/$1/embedded.log" 2>&1 || rc=$?
  [[ $rc -eq $2 ]] || fail "embedded $1: exit status $rc, not $2"
  grep -q "$3" "$work/$1/embedded.log" || fail "embedded $1: no '$3'"
}
embedded segv 139 "fatal: SIGSEGV (segmentation fault) in f1/bad step(): the process ends"
embedded exit 70 "fatal: exit() called in f1/bad step(): a plugin may not end the process"
embedded _exit 70 "fatal: _exit() called in f1/bad step(): a plugin may not end the process"
embedded quick_exit 70 "fatal: quick_exit() called in f1/bad step(): a plugin may not end the process"
embedded hang 71 "fatal: f1/bad step() has not returned for 1.0 s (its plugin is stuck): the process ends"
echo "embedded: each fault ended the run with its status and where it happened"

processes() {  # <fault> <how f1's process ended> <what f1's log says>
  local rc=0
  timeout 80 "$comutar" -P "$plugins" --step-timeout 1 sim "$work/$1/scenario.json" --processes --speed 4 -d "$domain" \
    -w 20 -o "$work/$1/out" --no-images > "$work/$1/processes.log" 2>&1 || rc=$?
  [[ $rc -eq 0 ]] || fail "across processes, $1: exit status $rc, not 0"
  grep -q "the process of robot f1 ended on its own ($2)" "$work/$1/processes.log" || fail "$1: f1's end was not reported"
  grep -q "$3" "$work/$1/out/f1.log" || fail "$1: f1's log does not say '$3'"
  grep -q "task job: completed at .* by ok1" "$work/$1/processes.log" || fail "$1: ok1 did not complete the task"
}
processes segv "killed by signal 11" "fatal: SIGSEGV (segmentation fault) in f1/bad step()"
processes _exit "exit status 70" "fatal: _exit() called in f1/bad step(): a plugin may not end the process"
processes hang "exit status 71" "leaving the DDS domain, so that the robot's tasks move"
grep -q "task job: f1 is gone (it left the domain); the coalition re-forms" "$work/hang/processes.log" ||
  fail "the stuck f1 did not leave the domain: the dispatcher did not see it go"
echo "across processes: the fault was reported and ok1 completed the task"

rc=0
"$comutar" -P "$plugins" robot "$work/exit/f1.json" -a bad --restarts 2 -d "$domain" -t 20 > "$work/supervised.log" 2>&1 || rc=$?
[[ $rc -eq 1 ]] || fail "supervised: exit status $rc, not 1"
[[ $(grep -c "DDS participant 'f1'" "$work/supervised.log") -eq 3 ]] || fail "supervised: f1 did not run 3 times"
[[ $(grep -c "\[supervisor\] the robot process [0-9]* ended: a plugin called exit() inside a hook" "$work/supervised.log") -eq 3 ]] ||
  fail "supervised: the faults were not reported"
grep -q "\[supervisor\] restarting it in 2 s (restart 2 of 2)" "$work/supervised.log" || fail "supervised: no backoff"
grep -q "\[supervisor\] giving up after 2 restart(s)" "$work/supervised.log" || fail "supervised: it did not give up"
rc=0
"$comutar" -P "$plugins" robot "$work/exit_group/f1.json" -a bad --restarts 1 -d "$domain" -t 20 > "$work/group.log" 2>&1 || rc=$?
[[ $rc -eq 1 ]] || fail "supervised exit_group: exit status $rc, not 1"
[[ $(grep -c "\[supervisor\] the robot process [0-9]* ended: it ended with status 0 without going through exit()" \
  "$work/group.log") -eq 2 ]] || fail "supervised: the exit_group ends were not reported: $(cat "$work/group.log")"
"$comutar" -P "$plugins" robot "$dir/ok1.json" --restarts 2 -d "$domain" -t 1 > "$work/clean.log" 2>&1 ||
  fail "a supervised robot that ended cleanly did not exit 0"
[[ $(grep -c "DDS participant 'ok1'" "$work/clean.log") -eq 1 ]] || fail "a clean end was restarted"
"$comutar" -P "$plugins" robot "$dir/ok1.json" --restarts 2 -d "$domain" -t 60 > "$work/term.log" 2>&1 &
supervisor=$!
pids+=($supervisor)
wait_for "$work/term.log" "DDS participant 'ok1'" 10 || fail "the supervised robot did not start"
kill -TERM "$supervisor"
rc=0
wait "$supervisor" || rc=$?
[[ $rc -eq 0 ]] || fail "SIGTERM to the supervisor: exit status $rc, not 0"
grep -q "\[ok1 t=.*\] stopped" "$work/term.log" || fail "SIGTERM did not reach the robot: $(cat "$work/term.log")"
! pgrep -f "robot $dir/ok1.json" > /dev/null || fail "the robot process outlived its supervisor"
echo "supervised: 3 faults reported, 2 restarts, then it gave up; exit_group reported; a clean end and SIGTERM exit 0"
