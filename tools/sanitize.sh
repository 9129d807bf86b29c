#!/usr/bin/env bash
# The test suite under AddressSanitizer and UndefinedBehaviorSanitizer (issue 10, item 6; README
# "Tests"): configures build-asan/ with -DARM_SANITIZE=address,undefined at -O1, builds it (no
# benchmarks) and runs every test that runs in one process with ctest. Any sanitizer report fails
# the test it happens in: UBSan does not recover (-fno-sanitize-recover), ASan aborts on its first
# error, LeakSanitizer reports leaks at exit.
# Left out, and run by the normal build only: the tests in network namespaces and the safety
# tests (realtime 1 kHz loops with wall-clock deadlines, which the sanitizers' 2-3x slowdown
# would turn into missed deadlines rather than findings), the lint tests (no compiled code) and
# the libFuzzer run (its own ASan+UBSan build, tools/fuzz.sh).
#
#   tools/sanitize.sh                 configure, build, run (tools/test.sh calls it after ctest)
#   tools/sanitize.sh -R plant        only the tests matching a ctest regex
# Options: --build DIR (default build-asan), -j N (build jobs, default nproc), other arguments go
# to ctest. Exit status: ctest's.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build="$root/build-asan"
jobs=$(nproc)
ctest_args=()
while [[ $# -gt 0 ]]; do
  case "$1" in
    --build) build="$2"; shift 2 ;;
    -j) jobs="$2"; shift 2 ;;
    -h|--help) sed -n '2,17p' "$0"; exit 0 ;;
    *) ctest_args+=("$1"); shift ;;
  esac
done
launcher=()
if command -v ccache >/dev/null; then
  launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
fi
t0=$(date +%s)
echo "sanitize: building $build (ASan + UBSan, -O1)"
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=None -DCMAKE_CXX_FLAGS="-O1 -g1" \
  -DARM_SANITIZE=address,undefined -DARM_BUILD_BENCH=OFF -DARM_WERROR=ON "${launcher[@]}" >/dev/null
cmake --build "$build" -j"$jobs"
echo "sanitize: built in $(( $(date +%s) - t0 )) s; running the in-process tests"
# halt_on_error and abort_on_error make a report a failed test; the suppressions file names the
# third-party findings we cannot fix (each with its reason).
export ASAN_OPTIONS="abort_on_error=1:halt_on_error=1:detect_stack_use_after_return=0:${ASAN_OPTIONS:-}"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1:suppressions=$root/tools/ubsan.supp:${UBSAN_OPTIONS:-}"
export LSAN_OPTIONS="suppressions=$root/tools/lsan.supp:${LSAN_OPTIONS:-}"
ctest --test-dir "$build" --output-on-failure -j"$(nproc)" --timeout 600 \
  -E 'netns|^safety_|^lint_|^fuzz_short_run' "${ctest_args[@]}"
