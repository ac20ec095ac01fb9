#!/usr/bin/env bash
# Files and numbers a user (or an attacker with a manifest) hands comutar: each is refused with
# a clear error and exit 1 (2 for a bad command line), never an abort, a hang or a run that
# never ends. Before the fix, 1e400 aborted every entry point (SIGABRT), /dev/zero was read until
# memory ran out, a FIFO blocked forever, and validate never looked at worlds (issue #17, item 3).
# Usage: bad_inputs.sh <comutar> <scenario dir (transport_survey)>
set -euo pipefail
comutar=$1
dir=$2
source "$(dirname "$0")/prologue.sh"
test_prologue bad_inputs

# expect <exit code> <message> <command...>: the command exits so within 20 s, saying so on stderr.
expect() {
  local want=$1 message=$2
  shift 2
  local rc=0
  timeout 20 "$@" > "$work/out.log" 2> "$work/err.log" || rc=$?
  [[ $rc -ne 124 ]] || fail "$* did not end within 20 s"
  [[ $rc -eq $want ]] || fail "$* exited $rc, not $want: $(cat "$work/err.log")"
  grep -qF -- "$message" "$work/err.log" || fail "$* did not say '$message': $(cat "$work/err.log")"
  if grep -q "terminate called\|Aborted" "$work/err.log"; then fail "$* aborted"; fi
}

sed 's/"max_linear_velocity": 0.5/"max_linear_velocity": 1e400/' "$dir/r1.json" > "$work/overflow.json"
grep -q 1e400 "$work/overflow.json" || fail "the test's manifest has no 1e400"
expect 1 "overflow.json: /kinematics/max_linear_velocity: the number 1e400 does not fit a double" \
  "$comutar" validate "$work/overflow.json"
expect 1 "/dev/zero is a character device, not a regular file" "$comutar" validate /dev/zero
mkfifo "$work/fifo.json"
expect 1 "fifo.json is a FIFO, not a regular file" "$comutar" validate "$work/fifo.json"
expect 1 "is a directory, not a regular file" "$comutar" validate "$work"
head -c $((17 << 20)) /dev/zero | tr '\0' ' ' > "$work/huge.json"
expect 1 "huge.json is 17825792 bytes; an input file may have 16777216 at most" "$comutar" validate "$work/huge.json"
expect 1 "cannot open" "$comutar" validate "$work/missing.json"

# A scenario's clock: a time step or a duration that would never end.
cp "$dir"/*.json "$work/"
jq_set() {  # jq_set <key> <value> <out>: the scenario with one top-level key set
  python3 -c 'import json,sys; s=json.load(open(sys.argv[1])); s[sys.argv[2]]=json.loads(sys.argv[3]); json.dump(s,open(sys.argv[4],"w"))' \
    "$work/scenario.json" "$1" "$2" "$3"
}
jq_set time_step 5e-324 "$work/tiny_step.json"
expect 1 "tiny_step.json: /time_step:" "$comutar" validate "$work/tiny_step.json"
grep -q "is outside \[0.001, 1\] s" "$work/err.log" || fail "no range for the time step: $(cat "$work/err.log")"
expect 1 "tiny_step.json: /time_step:" "$comutar" sim "$work/tiny_step.json" --no-images
jq_set duration 1e12 "$work/forever.json"
expect 1 "forever.json: /duration:" "$comutar" validate "$work/forever.json"
grep -q "is more than 2592000 s (30 days)" "$work/err.log" || fail "no bound on the duration: $(cat "$work/err.log")"

# Worlds: validate checks them, on their own and through their scenario; no entry point aborts.
python3 -c 'import json,sys; w=json.load(open(sys.argv[1])); w["obstacles"][0]["radius"]=-1; json.dump(w,open(sys.argv[2],"w"))' \
  "$work/world.json" "$work/bad_world.json"
expect 1 "bad_world.json: /obstacles/0/radius: -1 must be positive" "$comutar" validate "$work/bad_world.json"
jq_set world '"bad_world.json"' "$work/bad_world_scenario.json"
expect 1 "bad_world.json: /obstacles/0/radius: -1 must be positive" "$comutar" validate "$work/bad_world_scenario.json"
sed 's/"radius": \([0-9.]*\)/"radius": 1e400/' "$work/world.json" > "$work/overflow_world.json"
expect 1 "overflow_world.json: /obstacles/0/radius: the number 1e400 does not fit a double" \
  "$comutar" validate "$work/overflow_world.json"
jq_set world '"overflow_world.json"' "$work/overflow_world_scenario.json"
expect 1 "malformed JSON (or a number that does not fit a double)" "$comutar" sim "$work/overflow_world_scenario.json" --no-images
python3 -c 'import json,sys; w=json.load(open(sys.argv[1])); w["bounds"]=[-1e6, 1e6, -1, 1]; json.dump(w,open(sys.argv[2],"w"))' \
  "$work/world.json" "$work/vast_world.json"
expect 1 "vast_world.json: /bounds: a world spans at most 10 km" "$comutar" validate "$work/vast_world.json"
expect 1 "world file /dev/zero is not a regular file" "$comutar" robot "$dir/r1.json" --world /dev/zero -t 1

# A manifest that names its plugin by an absolute path, or searches an absolute folder: code its
# author chose. Refused (and nothing loaded) unless --trust-plugin-paths says so.
localize=$(find "$(dirname "$comutar")/.." -name libcomutar_localize.so -print -quit)
[[ -n "$localize" ]] || fail "no libcomutar_localize.so beside $comutar"
localize=$(realpath "$localize")
python3 -c 'import json,sys; r=json.load(open(sys.argv[1])); r["plugins"]=[sys.argv[2]]; r["actions"]=[a for a in r["actions"] if a["name"]=="localize"]; json.dump(r,open(sys.argv[3],"w"))' \
  "$dir/r1.json" "$localize" "$work/by_path.json"
expect 1 "by_path.json: /plugins/0: '$localize' is a file path" "$comutar" validate "$work/by_path.json"
grep -qF -- "--trust-plugin-paths" "$work/err.log" || fail "the refusal does not say how to allow it"
expect 1 "is a file path" "$comutar" robot "$work/by_path.json" -t 1
timeout 20 "$comutar" --trust-plugin-paths validate "$work/by_path.json" > "$work/trusted.log" 2>&1 ||
  fail "--trust-plugin-paths did not load the plugin by its path: $(cat "$work/trusted.log")"
python3 -c 'import json,sys; r=json.load(open(sys.argv[1])); r["plugin_paths"]=[sys.argv[2]]; json.dump(r,open(sys.argv[3],"w"))' \
  "$dir/r1.json" "$(dirname "$localize")" "$work/abs_folder.json"
expect 1 "abs_folder.json: /plugin_paths/0: '$(dirname "$localize")' is an absolute folder" "$comutar" validate "$work/abs_folder.json"

# The command line: a control period of 5e-324 s, a speed of 1e9.
expect 2 "--time-step" "$comutar" robot "$dir/r1.json" --time-step 5e-324 -t 1
expect 2 "--speed" "$comutar" sim "$work/scenario.json" --processes --speed 1e9
echo "bad_inputs: 1e400, /dev/zero, a FIFO, a directory, 17 MiB, 5e-324 s steps, 1e12 s runs, bad and vast worlds, plugins by absolute path: all refused"
