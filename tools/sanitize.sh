#!/usr/bin/env bash
# The test suite under AddressSanitizer and UndefinedBehaviorSanitizer (README
# "Tests"): configures build-asan/ with clang and -DARM_SANITIZE=address,undefined at -O1, builds
# it (no benchmarks) and runs every test that runs in one process with ctest. tools/test.sh (CI)
# runs it after the normal suite. Any sanitizer report fails the test it happens in: ASan and
# UBSan stop at their first report (halt_on_error), LeakSanitizer reports leaks at exit. The
# canary tests (sanitizer_canary_reports_*) fail if the sanitizers were silently off.
# Why clang: UBSan can leave Eigen's headers alone (tools/ubsan_ignore.txt), which halves the
# build, and GCC has no ignore list; its sanitized tests also run faster. Why a unity build
# (CMAKE_UNITY_BUILD, up to 8 files of a target per unit): the headers and Eigen's instantiations
# are compiled once per unit instead of once per file, which halves the build again; the normal
# build is not one, so it still checks that every file includes what it uses, and a name two
# files of a target both define fails this build.
# The fuzz harnesses in this tree are libFuzzer binaries (tests/fuzz/CMakeLists.txt), so the
# short fuzz run (fuzz_short_run_*) runs here, with no build of its own.
# Left out, and run by the normal build only: the tests in network namespaces and the safety
# tests (realtime 1 kHz loops with wall-clock deadlines, which the sanitizers' slowdown would turn
# into missed deadlines rather than findings) and the lint tests (no compiled code).
#
#   tools/sanitize.sh                 configure, build, run
#   tools/sanitize.sh -R plant        only the tests matching a ctest regex
#   tools/sanitize.sh --build-only    configure and build (tools/test.sh runs this beside the
#   tools/sanitize.sh --test-only     normal tests, then the tests)
# Options: --build DIR (default build-asan), -j N (build jobs, default nproc), other arguments go
# to ctest. Exit status: the build's, then ctest's.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build="$root/build-asan"
jobs=$(nproc)
phase=all
ctest_args=()
while [[ $# -gt 0 ]]; do
  case "$1" in
    --build) build="$2"; shift 2 ;;
    -j) jobs="$2"; shift 2 ;;
    --build-only) phase=build; shift ;;
    --test-only) phase=test; shift ;;
    -h|--help) sed -n '2,/^set -euo/p' "$0" | sed '$d'; exit 0 ;;
    *) ctest_args+=("$1"); shift ;;
  esac
done
for tool in clang clang++ ninja; do
  command -v "$tool" >/dev/null || {
    echo "sanitize: $tool not found (tools/setup.sh installs it)" >&2; exit 2; }
done
if [ "$phase" != test ]; then
  launcher=()
  if command -v ccache >/dev/null; then
    launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
  fi
  # A tree configured with another compiler or generator cannot be reconfigured in place.
  if [ -f "$build/CMakeCache.txt" ] &&
    ! grep -q '^CMAKE_CXX_COMPILER:[A-Z]*=.*clang++' "$build/CMakeCache.txt"; then
    echo "sanitize: $build was configured with another compiler; starting it afresh"
    rm -rf "$build"
  fi
  t0=$(date +%s)
  echo "sanitize: building $build (clang, ASan + UBSan, -O1)"
  cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=None -DCMAKE_C_COMPILER=clang \
    -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_CXX_FLAGS="-O1 -g1" -DARM_SANITIZE=address,undefined \
    -DARM_BUILD_BENCH=OFF -DARM_WERROR=ON -DCMAKE_UNITY_BUILD=ON "${launcher[@]}" >/dev/null
  cmake --build "$build" -j"$jobs"
  echo "sanitize: built in $(( $(date +%s) - t0 )) s"
  [ "$phase" = build ] && exit 0
fi
[ -f "$build/CTestTestfile.cmake" ] || {
  echo "sanitize: $build is not built (run tools/sanitize.sh --build-only first)" >&2; exit 2; }
echo "sanitize: running the in-process tests in $build"
# halt_on_error and abort_on_error make a report a failed test; the suppressions files name the
# third-party findings we cannot fix (each with its reason).
export ASAN_OPTIONS="abort_on_error=1:halt_on_error=1:detect_stack_use_after_return=0:${ASAN_OPTIONS:-}"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1:suppressions=$root/tools/ubsan.supp:${UBSAN_OPTIONS:-}"
export LSAN_OPTIONS="suppressions=$root/tools/lsan.supp:${LSAN_OPTIONS:-}"
# (not the install test, which builds a project of its own without the sanitizers, nor the CLI
# pages, which the normal build checks)
ctest --test-dir "$build" --output-on-failure -j"$(nproc)" --timeout 600 \
  -E 'netns|^safety_|^lint_|^installed_tree|^cli_docs' "${ctest_args[@]}"
