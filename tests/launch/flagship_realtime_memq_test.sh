#!/usr/bin/env bash
# The flagship with --clock realtime over memq:// (arm-sim, one process, no root): its scenario
# events fire at their scenario time (sim time since the plant started), not at the first state
# (whose utime is wall time, long past 2 s): the launcher exits 0 with every expectation met (the
# swap to computed_torque bracketed at t = 2 s, the set point of t = 4 s reached), and the
# controller says it took the set point at t = 4 s of sim time. Runs the flagship's 6 s at
# wall speed.
#   usage: flagship_realtime_memq_test.sh <source dir> <build dir>
set -u
src=${1:?usage: $0 <source dir> <build dir>}
build=${2:?usage: $0 <source dir> <build dir>}
command -v python3 >/dev/null 2>&1 || { echo "SKIP: python3 is not installed"; exit 77; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
passes=0 failures=0
ok() { passes=$((passes + 1)); echo "ok: $*"; }
bad() { failures=$((failures + 1)); echo "FAIL: $*"; }
. "$(dirname "$0")/flagship_realtime_checks.sh"

flagship_realtime_copy "$src" "$tmp/flagship.yaml"
"$src/launch/arm-launch" --build-dir "$build" --memq --clock realtime --progress 0 \
  --log "$tmp/run.lcm" "$tmp/flagship.yaml" >"$tmp/out" 2>"$tmp/err"
check_flagship_realtime $? "$tmp/out" "$tmp/err" "$build" "$src" "$tmp/run.lcm" "$tmp/flagship.yaml"

echo "$passes passed, $failures failed"
[ "$failures" -eq 0 ]
