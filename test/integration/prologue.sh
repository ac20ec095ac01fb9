# The shared start of comutar's script tests. Source it after `set -euo pipefail`, then call
# `test_prologue <name>`:
#   $work                  a fresh folder, removed when the script exits
#   pids+=($!)             background processes to stop when the script exits (SIGTERM, then
#                          SIGKILL after 2 s), so a failing test leaves nothing running
#   fail <message>         prints FAIL: <message> and every log under $work, exits 1
#   wait_for <file> <pattern> <seconds>   true once <pattern> appears in <file>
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
