#!/usr/bin/env bash
# Runs each libFuzzer harness of a COMUTAR_FUZZ build on its seed corpus for a bounded number of
# executions (cmake/dev.sh test does, with the default), or as long as asked:
#   test/fuzz/run.sh <fuzz build dir> [executions per harness, default 20000] [seconds at most, default 60]
# New inputs go into a copy of the corpus, never into the source tree. A crash, leak, undefined
# behaviour or timeout fails the run, and the input that caused it is kept and named.
set -euo pipefail
build=$1
runs=${2:-20000}
seconds=${3:-60}
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
work=$(mktemp -d "${TMPDIR:-/tmp}/comutar_fuzz.XXXXXX")
for name in query manifest world messages; do
  fuzzer="$build/test/fuzz/fuzz_$name"
  [[ -x "$fuzzer" ]] || { echo "error: $fuzzer is not built (cmake --build $build --target comutar_fuzzers)"; exit 1; }
  mkdir -p "$work/$name"
  cp "$here/corpus/$name"/* "$work/$name/"
  start=$SECONDS
  if ! "$fuzzer" -runs="$runs" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -max_len=65536 \
      -artifact_prefix="$work/crash-$name-" "$work/$name" > "$work/$name.log" 2>&1; then
    tail -n 40 "$work/$name.log"
    echo "FAIL: fuzz_$name found a fault; the input is kept in $(ls "$work"/crash-"$name"-* 2>/dev/null | head -1)"
    exit 1
  fi
  done_runs=$(grep -oE 'Done [0-9]+ runs' "$work/$name.log" | grep -oE '[0-9]+' || echo "?")
  edges=$(grep -oE 'cov: [0-9]+' "$work/$name.log" | tail -1 | grep -oE '[0-9]+' || echo "?")
  echo "fuzz_$name: $done_runs executions in $((SECONDS - start)) s, no fault (coverage $edges edges, corpus of $(ls "$work/$name" | wc -l) inputs)"
done
rm -rf "$work"
