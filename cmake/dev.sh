#!/usr/bin/env bash
# The project's two entry points, as the README gives them:
#   cmake/dev.sh demo   install what is missing, build, run the demo scenario
#   cmake/dev.sh test   install what is missing, build, check the lock annotations with clang,
#                       run the fuzz harnesses a while, run the whole test suite (without `slow`)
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

case "$1" in
  build)
    configure_and_build ;;
  demo)
    configure_and_build
    "$build/bin/comutar" demo scenarios/admission_demo/scenario.json ;;
  test)
    configure_and_build
    check_with_clang
    # Slow experiments carry the label `slow` and run with: ctest --test-dir build -L slow
    ctest --test-dir "$build" -j "$jobs" --output-on-failure -LE slow ;;
  *) usage ;;
esac
