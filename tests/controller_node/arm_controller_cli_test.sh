#!/usr/bin/env bash
# arm-controller's command line: --list-laws, one-line errors with exit 2, and a clean stop on
# SIGTERM with its summary line. Usage: arm_controller_cli_test.sh <path to arm-controller>
# Wall clock (label wallclock): the node runs on the wall clock until SIGTERM; nothing is timed.
set -u
tool="$1"
passes=0 failures=0
refuses() {  # refuses <description> <expected text> <args...>
  local what="$1" expect="$2"; shift 2
  local err status
  err=$("$tool" "$@" 2>&1 >/dev/null); status=$?
  if [ $status -eq 2 ] && [ "$(printf '%s\n' "$err" | wc -l)" -eq 1 ] && [[ "$err" == *"$expect"* ]]; then
    passes=$((passes + 1))
  else
    failures=$((failures + 1)); echo "FAIL: $what (exit $status): $err"
  fi
}

laws=$("$tool" --list-laws)
if [[ "$laws" == *pd_gravity* && "$laws" == *computed_torque* ]]; then passes=$((passes + 1)); else
  failures=$((failures + 1)); echo "FAIL: --list-laws: $laws"; fi

refuses "unknown robot" "unknown robot 'r2d2'" --robot r2d2 --law pd_gravity
refuses "unknown law" "unknown law 'nope'" --robot planar_2link --law nope
refuses "indefinite gain" "not positive definite" --robot planar_2link --law pd_gravity --gain kp=-1
refuses "gain without law" "--gain needs --law" --robot planar_2link --gain kp=1
refuses "malformed gain" "is not name=value" --robot planar_2link --law pd_gravity --gain kp
# The certificate guard's options: each refusal names the option and what is wrong.
refuses "unknown guard law" "--guard: unknown guard law 'pd_gravty'; known laws:" --robot planar_2link --law pd_gravity --guard pd_gravty
refuses "guard gains refused" "guard law 'pd_gravity' refuses its gains" --robot planar_2link --law pd_gravity --guard pd_gravity:kp=-1
refuses "malformed guard gain" "--guard: gain 'kp' is not name=value" --robot planar_2link --law pd_gravity --guard pd_gravity:kp
refuses "guard without a law" "no law before ':'" --robot planar_2link --guard :kp=1
refuses "guard law ignores q_d" "does not follow a joint set point" --robot planar_2link --law pd_gravity --guard gradient
refuses "guard tuning without a guard" "need --guard" --robot planar_2link --law pd_gravity --guard-violations 3
refuses "zero guard violations" "--guard-violations" --robot planar_2link --law pd_gravity --guard pd_gravity --guard-violations 0
# An error names where the value came from: the scenario's key, or the flag.
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
printf 'robot: planar_2link\ncontroller: {law: pd_gravity, rest: {speed: 0}}\n' >"$tmp/rest.yaml"
refuses "scenario value out of range" "key 'controller.rest.speed': must be > 0" --scenario "$tmp/rest.yaml"
printf 'robot: planar_2link\ncontroller: {set_point: [0.1, 0.2]}\n' >"$tmp/set_point.yaml"
refuses "scenario set point for another robot" "key 'controller.set_point': has 2 entries but robot 'pendulum_1dof' has 1 joints" --scenario "$tmp/set_point.yaml" --robot pendulum_1dof
refuses "flag set point of the wrong size" "--set-point: has 3 entries but robot 'planar_2link' has 2 joints" --robot planar_2link --set-point 0.1,0.2,0.3

log=$(mktemp)
# memq:// has no other process: the node waits for states until SIGTERM, then says what it did.
"$tool" --robot planar_2link --law pd_gravity --lcm-url memq:// --clock lockstep 2>"$log" &
pid=$!
sleep 0.5
kill -TERM $pid
wait $pid; status=$?
if [ $status -eq 0 ] && grep -q "stopped by signal" "$log"; then passes=$((passes + 1)); else
  failures=$((failures + 1)); echo "FAIL: SIGTERM (exit $status)"; cat "$log"; fi
rm -f "$log"

echo "$passes passed, $failures failed"
[ $failures -eq 0 ]
