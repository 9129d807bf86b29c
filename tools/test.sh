#!/usr/bin/env bash
# The test command: build everything (warnings are errors), run every test with ctest, then the
# in-process tests again under AddressSanitizer and UBSan (tools/sanitize.sh, clang, build-asan/).
# The sanitized tree builds while the normal tests run, at the lowest CPU priority (SCHED_IDLE):
# it gets only the cycles the tests leave idle (many of them wait on 1 kHz wall-clock loops), so
# the tests' timing is not disturbed; once they are done it continues at the normal priority,
# and the sanitized tests run after it.
#   tools/test.sh                       both (what CI runs)
#   ARM_SKIP_SANITIZE=1 tools/test.sh   the normal build and its tests only
# Extra arguments go to cmake's configure step of the normal build. Exit status: 0 when both
# suites pass.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
"$root/tools/build.sh" "$@"
san_pid=""
san_log="$root/build/sanitize-build.log"
stop_background() { [ -n "$san_pid" ] && kill -- "-$san_pid" 2>/dev/null; true; }
# Once the normal tests are done nothing is left to protect: the rest of the sanitized build
# runs at the normal priority (at SCHED_IDLE it would wait for ever on a machine that other work
# keeps busy). Twice: a compiler forked during the first pass inherited the old policy.
promote_background() {
  local pass p
  for pass in 1 2; do
    for p in $(pgrep -g "$san_pid" 2>/dev/null); do
      chrt --other -p 0 "$p" 2>/dev/null
      renice -n 0 -p "$p" >/dev/null 2>&1
    done
  done
  echo 0 >"/proc/$san_pid/autogroup" 2>/dev/null
  true
}
trap stop_background EXIT
if [ "${ARM_SKIP_SANITIZE:-0}" != 1 ]; then
  idle=(chrt --idle 0)
  "${idle[@]}" true 2>/dev/null || idle=(nice -n 19)
  echo "test: building the sanitized tree beside the tests (${idle[*]}; log: $san_log)"
  # setsid: its own process group, so that an interrupted run stops the whole build. A new
  # session is also a new autogroup, which the kernel shares the CPU with fairly whatever the
  # policy inside it (the first CI run gave the build half the CPU and doubled clang-tidy's
  # time): the build's autogroup gets nice 19.
  setsid bash -c 'echo 19 >/proc/self/autogroup 2>/dev/null; exec "$@"' sanitize \
    "${idle[@]}" "$root/tools/sanitize.sh" --build-only >"$san_log" 2>&1 &
  san_pid=$!
fi
rc=0
ctest --test-dir "$root/build" --output-on-failure -j"$(nproc)" --timeout 600 || rc=$?
if [ -n "$san_pid" ]; then
  echo "test: the normal suite is done (exit $rc); waiting for the sanitized build"
  promote_background
  build_rc=0
  wait "$san_pid" || build_rc=$?
  san_pid=""
  if [ "$build_rc" -eq 0 ]; then
    tail -n 1 "$san_log"
    "$root/tools/sanitize.sh" --test-only || rc=$?
  else
    echo "test: the sanitized build failed (exit $build_rc); the end of $san_log:"
    tail -n 40 "$san_log"
    rc=1
  fi
fi
# A test that ctest killed at its timeout could not delete its network namespaces.
# shellcheck source=../tests/support/reap_stale_netns.sh
. "$root/tests/support/reap_stale_netns.sh"
[ "$(id -u)" -ne 0 ] || reap_stale_netns
exit "$rc"
