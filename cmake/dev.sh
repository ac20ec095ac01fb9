#!/usr/bin/env bash
# The project's two entry points, as the README gives them:
#   cmake/dev.sh demo   install what is missing, build, run the demo scenario
#   cmake/dev.sh test   install what is missing, build, check the lock annotations with clang,
#                       run the fuzz harnesses a while, run the DDS tests under ThreadSanitizer,
#                       run the whole test suite (without `slow`)
# Environment: BUILD_DIR (default build), JOBS (default 2), CI=true adds -Werror.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$here"
build=${BUILD_DIR:-build}
jobs=${JOBS:-2}

usage() { echo "usage: $0 demo|test|build" >&2; exit 2; }
[[ $# -ge 1 ]] || usage

bash cmake/install-deps.sh

configure_and_build() {
  local werror=OFF
  [[ "${CI:-}" == "true" ]] && werror=ON
  cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCOMUTAR_WERROR="$werror" > "$build.configure.log" 2>&1 \
    || { cat "$build.configure.log"; exit 1; }
  cmake --build "$build" -j "$jobs"
}

# The core's modules built with clang: with -Wthread-safety, so that a lock annotation
# (core/src/model/sync.hpp) broken anywhere fails the build (every module, the DDS one included:
# only the generated types are C++17, test/fuzz/CMakeLists.txt); and with AddressSanitizer,
# UndefinedBehaviorSanitizer and libFuzzer, for the fuzz harnesses of test/fuzz, each then run on
# its seeds for a bounded number of executions (test/fuzz/run.sh).
check_with_clang() {
  local tsa="$build-thread-safety"
  cmake -S . -B "$tsa" -G Ninja -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=Debug -DCOMUTAR_THREAD_SAFETY=ON \
    -DCOMUTAR_FUZZ=ON -DCOMUTAR_BUILD_TESTS=OFF -DCOMUTAR_BUILD_BENCH=OFF > "$tsa.configure.log" 2>&1 \
    || { cat "$tsa.configure.log"; exit 1; }
  cmake --build "$tsa" -j "$jobs" --target comutar_module_model comutar_module_plugin comutar_module_manifest \
    comutar_module_feasibility comutar_module_robot comutar_module_dataplane comutar_module_allocation \
    comutar_module_embedded comutar_module_distributed comutar_module_ros2 comutar_module_security \
    comutar_module_dds comutar_module_dispatch comutar_module_simhost comutar_fuzzers
  echo "thread safety: the lock annotations hold (clang -Wthread-safety)"
  bash test/fuzz/run.sh "$tsa"
}

# The DDS tests built with ThreadSanitizer (g++), in a tree of their own, each run once: a data
# race, or a mutex misused, in comutar's code fails the build (test/tsan/tsan_check.py says
# which reports count; Fast DDS's own are counted, not failed on). The control first: a program
# with a race the checker must report.
check_with_tsan() {
  local tsan="$build-tsan" logs="$build-tsan/tsan-logs"
  cmake -S . -B "$tsan" -G Ninja -DCMAKE_BUILD_TYPE=Tsan -DCOMUTAR_TSAN=ON -DCOMUTAR_BUILD_BENCH=OFF \
    -DCOMUTAR_BUILD_INTEROP_TESTS=OFF > "$tsan.configure.log" 2>&1 || { cat "$tsan.configure.log"; exit 1; }
  cmake --build "$tsan" -j "$jobs" --target tsan_race_probe data_plane_tests fleet_dds_tests auction_dds_tests
  rm -rf "$logs" && mkdir -p "$logs/probe"
  TSAN_OPTIONS="log_path=$logs/probe/log exitcode=0" "$tsan/test/tsan_race_probe" > /dev/null
  if python3 test/tsan/tsan_check.py "$logs/probe" > "$logs/probe.txt"; then
    cat "$logs/probe.txt"
    echo "thread sanitizer: the control's race was not reported: the check is broken" >&2
    exit 1
  fi
  echo "thread sanitizer: the control's race is reported"
  local t
  for t in data_plane_tests fleet_dds_tests auction_dds_tests; do
    mkdir -p "$logs/$t"
    TSAN_OPTIONS="detect_deadlocks=0 log_path=$logs/$t/log exitcode=0" "$tsan/test/$t" --gtest_brief=1 ||
      { echo "thread sanitizer: $t failed under ThreadSanitizer" >&2; exit 1; }
    python3 test/tsan/tsan_check.py "$logs/$t" ||
      { echo "thread sanitizer: $t: a report in comutar's code (above; every log in $logs/$t)" >&2; exit 1; }
  done
  echo "thread sanitizer: no data race in comutar's code in the DDS tests"
}

case "$1" in
  build)
    configure_and_build ;;
  demo)
    configure_and_build
    "$build/bin/comutar" demo scenarios/admission_demo/scenario.json ;;
  test)
    configure_and_build
    check_with_clang
    check_with_tsan
    # Slow experiments carry the label `slow` and run with: ctest --test-dir build -L slow
    ctest --test-dir "$build" -j "$jobs" --output-on-failure -LE slow ;;
  *) usage ;;
esac
