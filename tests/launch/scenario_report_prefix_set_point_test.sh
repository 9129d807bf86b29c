#!/usr/bin/env bash
# arm-scenario report --prefix / --set-point: one arm of a two-arm run (arm-sim --arms 2, memq://,
# no root needed), arm 1 started at its own set point 0.4 rad. Its report with --prefix
# pendulum_1dof_1 --set-point 0.4 meets the scenario's expect: (exit 0), the final error measured
# against q_set [0.4]; without --set-point the same arm fails final_error_below (exit 1: the
# scenario's set point is 0, 0.4 rad away); a prefix with no states says which channel it
# missed (exit 1); a set point of the wrong length or not finite is refused (exit 2) naming it.
#   usage: scenario_report_prefix_set_point_test.sh <source dir> <build dir>
set -u
src=${1:?usage: $0 <source dir> <build dir>}
build=${2:?usage: $0 <source dir> <build dir>}
sim="$build/launch/sim/arm-sim"
report="$build/launch/sim/arm-scenario"
for b in "$sim" "$report"; do [ -x "$b" ] || { echo "FAIL: $b is not built"; exit 1; }; done
scenario="$src/launch/scenarios/pd_setpoint_pendulum.yaml"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
passes=0 failures=0
ok() { passes=$((passes + 1)); echo "ok: $*"; }
bad() { failures=$((failures + 1)); echo "FAIL: $*"; }
# expect <exit status> <regex> <name> <arm-scenario report arguments...>
expect() {
  local want=$1 pattern=$2 name=$3; shift 3
  "$report" report "$scenario" "$tmp/two.lcm" "$@" >"$tmp/out" 2>&1
  local rc=$?
  if [ "$rc" -eq "$want" ] && grep -Eq -- "$pattern" "$tmp/out"; then ok "$name (exit $rc)"
  else bad "$name: exit $rc (expected $want), output:"; sed 's/^/  /' "$tmp/out"; fi
}

"$sim" --arms 2 --arm-set-point 1:0.4 --progress 0 --log "$tmp/two.lcm" "$scenario" >"$tmp/sim.out" 2>&1 ||
  { echo "FAIL: arm-sim failed:"; cat "$tmp/sim.out"; exit 1; }
expect 0 'final error \|q - q_set\| = [0-9.e-]+ rad \(q_set \[0\.4\]\)' \
  "arm 1 against its own set point meets every expectation" --prefix pendulum_1dof_1 --set-point 0.4
expect 1 'expect FAIL: final_error_below 0\.001 rad \(\|q - q_set\| = 0\.4 rad\)' \
  "arm 1 against the scenario's set point fails final_error_below" --prefix pendulum_1dof_1
expect 0 'scenario pd_setpoint_pendulum: all [0-9]+ expectations met' \
  "arm 0 (the scenario's set point) meets every expectation" --prefix pendulum_1dof_0
expect 1 'no nosuch/ARM_STATE in the log' "a prefix with no states names the channel" --prefix nosuch
expect 2 "--set-point has 2 values, but robot 'pendulum_1dof' of .* has 1 joints" \
  "a set point of the wrong length is refused" --prefix pendulum_1dof_1 --set-point 0.4,1
expect 2 '--set-point value 1 \(nan\) is not finite' "a non-finite set point is refused" \
  --prefix pendulum_1dof_1 --set-point nan
echo "scenario report --prefix/--set-point: $passes passed, $failures failed"
[ "$failures" -eq 0 ]
