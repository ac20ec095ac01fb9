#!/usr/bin/env bash
# A plugin author's path, end to end: install comutar into a prefix, build the example plugin
# from docs/examples/scan_stats in a folder outside the source tree with find_package(comutar),
# run its own tests (GoogleTest + comutar/testing.hpp), then validate and run a manifest that
# loads it.
# Usage: external_plugin.sh <comutar source dir> <comutar build dir>
set -euo pipefail
src=$1
build=$2
source "$(dirname "$0")/prologue.sh"
test_prologue external

cmake --install "$build" --prefix "$work/prefix" > "$work/install.log"
cp -r "$src/docs/examples/scan_stats" "$work/scan_stats"
cmake -S "$work/scan_stats" -B "$work/scan_stats/build" -DCMAKE_PREFIX_PATH="$work/prefix" \
  -DCMAKE_BUILD_TYPE=Release > "$work/configure.log"
cmake --build "$work/scan_stats/build" -j2 > "$work/build.log"
test -f "$work/scan_stats/build/libscan_stats.so"
# Its tests, out of tree with the installed SDK's testing header.
ctest --test-dir "$work/scan_stats/build" --output-on-failure > "$work/ctest.log" || { cat "$work/ctest.log"; exit 1; }
grep -q "100% tests passed" "$work/ctest.log" || { cat "$work/ctest.log"; exit 1; }

comutar="$work/prefix/bin/comutar"
"$comutar" validate "$work/scan_stats/robot.json"
"$comutar" plugin-info "$work/scan_stats/build/libscan_stats.so" | grep -q '"name": "scan_stats"'
out=$("$comutar" demo "$work/scan_stats/scenario.json")
echo "$out"
grep -q "admit inspector/stats: ADMITTED" <<<"$out"
grep -q "admit inspector/greedy_stats: REFUSED" <<<"$out"
grep -q "capable actions: inspector/stats inspector/greedy_stats" <<<"$out"
echo "external plugin: built outside the tree, loaded from a manifest, admitted and refused as expected"
