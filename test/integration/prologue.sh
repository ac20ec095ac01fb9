# The shared start of comutar's script tests. Source it after `set -euo pipefail`, then call
# `test_prologue <name>`:
#   $work                  a fresh folder, removed when the script exits
#   pids+=($!)             background processes to stop when the script exits (SIGTERM, then
#                          SIGKILL after 2 s), so a failing test leaves nothing running
#   fail <message>         prints FAIL: <message> and every log under $work, exits 1
#   wait_for <file> <pattern> <seconds>   true once <pattern> appears in <file>
#   expect_error <code> <log> <pattern> <why> -- command...
#                          runs the command into $work/<log>; fails unless it exits <code> and
#                          its output has <pattern>
#   fig4_coalition <sim log>   fails unless push_left's last award went to Fig. 4's coalition
#                          (left/push_box, left/import_data, right/export_data, detect_box, laser)
#   box_at_goal <sim log>  sets $box to "x y theta" of the simulator's last "box big at" line;
#                          fails unless it is within 0.1 m and 5 degrees of (3, 0, 0)
pids=()

test_cleanup() {
  local alive=()
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null && alive+=("$p"); done
  for _ in $(seq 20); do
    local any=0
    for p in "${alive[@]}"; do kill -0 "$p" 2>/dev/null && any=1; done
    ((any)) || break
    sleep 0.1
  done
  for p in "${alive[@]}"; do kill -9 "$p" 2>/dev/null || true; done
  rm -rf "$work"
}

test_prologue() {
  work=$(mktemp -d "${TMPDIR:-/tmp}/comutar_$1.XXXXXX")
  trap test_cleanup EXIT
}

fail() {
  echo "FAIL: $*"
  find "$work" -name '*.log' -print0 2>/dev/null | sort -z | xargs -0 -r tail -n +1
  exit 1
}

wait_for() {
  for _ in $(seq $(($3 * 10))); do grep -q "$2" "$1" && return 0; sleep 0.1; done
  return 1
}

expect_error() {
  local code=$1 log=$2 pattern=$3 why=$4
  shift 5
  set +e
  "$@" > "$work/$log" 2>&1
  local got=$?
  set -e
  [ "$got" = "$code" ] || fail "$why: exit $got, not $code"
  grep -q "$pattern" "$work/$log" || fail "$why: unclear error"
}

box_at_goal() {
  box=$(grep "\[sim\] box big at" "$1" | tail -1 | sed 's/.*at (\([-0-9.]*\), \([-0-9.]*\), \([-0-9.]*\) rad).*/\1 \2 \3/')
  [[ -n "$box" ]] || fail "the simulator did not report the box"
  local x y t
  read -r x y t <<< "$box"
  awk -v x="$x" -v y="$y" -v t="$t" 'BEGIN { exit !(x > 2.9 && x < 3.1 && y > -0.1 && y < 0.1 && t > -0.0873 && t < 0.0873) }' ||
    fail "box at ($x, $y, $t), not within 0.1 m and 5 degrees of (3, 0, 0)"
}

fig4_coalition() {
  local line member
  line=$(grep "auction push_left (push-box): won by" "$1" | tail -1) || fail "push_left was not allocated"
  for member in left/push_box left/import_data right/export_data right/detect_box right/laser; do
    [[ "$line" == *" $member"* ]] || fail "the coalition for push_left lacks $member: $line"
  done
}
