#!/usr/bin/env bash
# A bare URDF as a robot (model/README.md, "A bare URDF as a robot"), on the example of
# docs/new-robot.md (docs/examples/new_robot/): arm-model my_arm.urdf prints the model and marks
# the actuator data ASSUMED; arm-scenario check accepts `robot: my_arm.urdf` and marks it; the
# scenario runs through arm-launch --memq (lockstep, one process) and meets every expectation
# (final error below 1e-3 rad, no refusals, no certificate violation), with ASSUMED in the
# launcher's output, in the run report and in the log's provenance (armlog info). A bare URDF
# that is not valid, or is missing, is refused with the URDF loader's error naming the file
# (exit 2, nothing run). Lockstep: the outcome does not depend on timing.
#   usage: bare_urdf_robot_scenario_passes_memq_test.sh <source dir> <build dir>
set -u
src=${1:?usage: $0 <source dir> <build dir>}
build=${2:?usage: $0 <source dir> <build dir>}
example="$src/docs/examples/new_robot"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
passes=0 failures=0
ok() { passes=$((passes + 1)); echo "ok: $*"; }
bad() { failures=$((failures + 1)); echo "FAIL: $*"; }

"$build/tools/arm-model" "$example/my_arm.urdf" --q 0.5,0.5 >"$tmp/model" 2>&1 ||
  { bad "arm-model my_arm.urdf failed"; cat "$tmp/model"; }
grep -q "^robot my_arm (" "$tmp/model" && ok "arm-model loads the bare URDF" || bad "no robot line"
grep -q "actuator data ASSUMED" "$tmp/model" && ok "arm-model marks the actuator data ASSUMED" ||
  { bad "arm-model does not say ASSUMED"; cat "$tmp/model"; }
grep -Eq "shoulder +gear ratio 1, no motor \(ideal torque source\), torque limit 30 N m" "$tmp/model" &&
  ok "arm-model shows the default actuator (torque limit = URDF effort)" ||
  { bad "no default actuator line"; cat "$tmp/model"; }
"$build/tools/arm-model" "$example/my_arm.urdf" --json |
  python3 -c 'import json, sys; d = json.load(sys.stdin); assert d["actuators_assumed"] is True; assert [a["torque_limit_Nm"] for a in d["actuators"]] == [30.0, 15.0], d["actuators"]' &&
  ok "arm-model --json: actuators_assumed, limits 30 and 15 N m" || bad "arm-model --json"

"$build/launch/sim/arm-scenario" check "$example/my_arm_pd_gravity.yaml" >"$tmp/check" 2>&1 &&
  grep -q "robot my_arm (actuator data ASSUMED)" "$tmp/check" &&
  ok "arm-scenario check accepts robot: my_arm.urdf and marks it" || { bad "arm-scenario check"; cat "$tmp/check"; }

"$src/launch/arm-launch" --build-dir "$build" --memq --progress 0 --log "$tmp/run.lcm" \
  "$example/my_arm_pd_gravity.yaml" >"$tmp/run.out" 2>&1
rc=$?
[ $rc -eq 0 ] && ok "the scenario meets every expectation (launcher exit 0)" ||
  { bad "launcher exit $rc"; cat "$tmp/run.out"; }
grep -q "scenario my_arm_pd_gravity: all [0-9]* expectations met" "$tmp/run.out" &&
  ok "$(grep "expectations met" "$tmp/run.out")" || bad "no 'expectations met' line"
grep -q "arm-launch: robot my_arm is a bare URDF .*ASSUMED" "$tmp/run.out" &&
  ok "the launcher says the actuator data are ASSUMED" || bad "the launcher does not say ASSUMED"
grep -q "  robot my_arm (.*my_arm.urdf): actuator data ASSUMED" "$tmp/run.out" &&
  ok "the run report marks the robot ASSUMED" || bad "the run report does not say ASSUMED"
"$build/tools/armlog/armlog" info "$tmp/run.lcm" >"$tmp/info" 2>&1
grep -q "  robot     my_arm: .*my_arm.urdf .*; actuator data ASSUMED" "$tmp/info" &&
  ok "the log's provenance marks it ASSUMED" || { bad "armlog info does not say ASSUMED"; cat "$tmp/info"; }

# Bad URDFs keep their errors: a malformed one, a missing one (exit 2 before anything runs).
printf '<robot name="x"><link name="a">' >"$tmp/broken.urdf"
sed 's/robot: my_arm.urdf .*/robot: broken.urdf/' "$example/my_arm_pd_gravity.yaml" >"$tmp/broken.yaml"
sed 's/robot: my_arm.urdf .*/robot: nowhere.urdf/' "$example/my_arm_pd_gravity.yaml" >"$tmp/missing.yaml"
for case in broken:"broken.urdf: not a valid URDF" missing:"nowhere.urdf: cannot open URDF file"; do
  name=${case%%:*} want=${case#*:}
  "$src/launch/arm-launch" --build-dir "$build" --memq --progress 0 --log "$tmp/$name.lcm" \
    "$tmp/$name.yaml" >"$tmp/$name.out" 2>&1
  rc=$?
  if [ $rc -eq 2 ] && grep -qF "$want" "$tmp/$name.out" && [ ! -e "$tmp/$name.lcm" ]; then
    ok "a $name URDF is refused (exit 2): $(grep -F "$want" "$tmp/$name.out" | head -n 1)"
  else bad "$name URDF: exit $rc"; cat "$tmp/$name.out"; fi
done
echo "bare URDF robot: $passes passed, $failures failed"
[ "$failures" -eq 0 ]
