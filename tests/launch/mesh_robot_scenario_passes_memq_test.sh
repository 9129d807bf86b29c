#!/usr/bin/env bash
# A robot whose links are meshes (model/README.md, "Meshes"; docs/new-robot.md, section 6) runs
# through every node: the test writes planar_2link (launch/robots/planar_2link.urdf and .yaml,
# their sources) with link 1's collision box as a binary STL behind package:// and link 2's as an
# OBJ relative to the URDF, and two robot files: one with model.package_path, one without (the
# package then comes from ROS_PACKAGE_PATH). arm-model loads both; the PD + gravity scenario
# (Koditschek (1987), Theorem 3) passes through arm-launch --memq (lockstep, one process) with
# each; without a package path the launch is refused naming the URI (exit 2, nothing run).
# Final error below 1e-3 rad: the scenario's own expectation, as for the bare URDF example.
#   usage: mesh_robot_scenario_passes_memq_test.sh <source dir> <build dir>
set -u
src=${1:?usage: $0 <source dir> <build dir>}
build=${2:?usage: $0 <source dir> <build dir>}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
passes=0 failures=0
ok() { passes=$((passes + 1)); echo "ok: $*"; }
bad() { failures=$((failures + 1)); echo "FAIL: $*"; }

python3 - "$src" "$tmp" <<'PY'
import os, struct, sys
src, tmp = sys.argv[1], sys.argv[2]
os.makedirs(f"{tmp}/ws/mesh2link/meshes")
os.makedirs(f"{tmp}/ws/mesh2link/urdf/meshes")
def box(lo, hi):
    c = [(x, y, z) for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])]
    t = [(0, 1, 3), (0, 3, 2), (4, 6, 7), (4, 7, 5), (0, 4, 5), (0, 5, 1),
         (2, 3, 7), (2, 7, 6), (0, 2, 6), (0, 6, 4), (1, 5, 7), (1, 7, 3)]
    return c, t
c, t = box((-30, -30, -290), (30, 30, 30))  # link 1's box in mm, as planar_2link's
with open(f"{tmp}/ws/mesh2link/meshes/link1.stl", "wb") as f:
    f.write(b"binary".ljust(80, b" ") + struct.pack("<I", len(t)))
    for tri in t:
        f.write(struct.pack("<12fH", 0, 0, 0, *[v for i in tri for v in c[i]], 0))
c, t = box((-0.02, -0.02, -0.15), (0.02, 0.02, 0.15))  # link 2's, centred
with open(f"{tmp}/ws/mesh2link/urdf/meshes/link2.obj", "w") as f:
    f.writelines(f"v {x} {y} {z}\n" for x, y, z in c)
    f.writelines(f"f {a + 1} {b + 1} {d + 1}\n" for a, b, d in t)
urdf = open(f"{src}/launch/robots/planar_2link.urdf").read()
urdf = urdf.replace('<origin xyz="0 0 -0.13" rpy="0 0 0"/>\n      <geometry><box size="0.06 0.06 0.32"/>',
                    '<geometry><mesh filename="package://mesh2link/meshes/link1.stl" scale="0.001 0.001 0.001"/>', 1)
urdf = urdf.replace('<geometry><box size="0.04 0.04 0.30"/>', '<geometry><mesh filename="meshes/link2.obj"/>', 1)
assert urdf.count("<mesh") == 2, "planar_2link.urdf changed: update this test"
open(f"{tmp}/ws/mesh2link/urdf/mesh2link.urdf", "w").write(urdf)
robot = open(f"{src}/launch/robots/planar_2link.yaml").read()
robot = robot.replace("name: planar_2link", "name: mesh2link")
with_path = robot.replace("urdf: planar_2link.urdf", "package_path: [ws]\n  urdf: ws/mesh2link/urdf/mesh2link.urdf")
without = robot.replace("urdf: planar_2link.urdf", "urdf: ws/mesh2link/urdf/mesh2link.urdf")
assert with_path != robot and without != robot
open(f"{tmp}/mesh2link.yaml", "w").write(with_path)
open(f"{tmp}/mesh2link_env.yaml", "w").write(without)
scenario = """name: mesh2link_pd_gravity
robot: ROBOT
clock: lockstep
duration: 2.0
initial_q: [0.0, 0.0]
plant:
  motors: false
  friction: false
controller:
  law: pd_gravity
  gains:
    kp: [20.0, 4.0]                  # [N m/rad], as docs/examples/new_robot/my_arm_pd_gravity.yaml
    kd: [3.4, 0.45]                  # [N m s/rad]
  set_point: [0.5, 0.5]              # [rad]
expect:
  final_error_below: 1.0e-3          # [rad]
  max_refusals: 0
  swaps: []
"""
for name in ("mesh2link", "mesh2link_env"):
    open(f"{tmp}/{name}_pd_gravity.yaml", "w").write(scenario.replace("ROBOT", f"{name}.yaml"))
PY
[ $? -eq 0 ] || { echo "FAIL: could not write the meshed robot"; exit 1; }

unset ROS_PACKAGE_PATH
"$build/tools/arm-model" "$tmp/mesh2link.yaml" --q 0.5,0.5 >"$tmp/model" 2>&1 &&
  grep -q "^robot mesh2link (" "$tmp/model" && ok "arm-model loads the meshed robot (model.package_path)" ||
  { bad "arm-model mesh2link.yaml"; cat "$tmp/model"; }
ROS_PACKAGE_PATH="$tmp/nowhere:$tmp/ws/mesh2link" "$build/tools/arm-model" "$tmp/mesh2link_env.yaml" >"$tmp/model_env" 2>&1 &&
  ok "arm-model loads it through ROS_PACKAGE_PATH (the package folder itself)" ||
  { bad "arm-model mesh2link_env.yaml"; cat "$tmp/model_env"; }

run() {  # run <scenario> <name>: arm-launch --memq; 0 when every expectation is met
  "$src/launch/arm-launch" --build-dir "$build" --memq --progress 0 --log "$tmp/$2.lcm" \
    "$tmp/$1" >"$tmp/$2.out" 2>&1
}
run mesh2link_pd_gravity.yaml path && grep -q "scenario mesh2link_pd_gravity: all [0-9]* expectations met" "$tmp/path.out" &&
  ok "the scenario passes with model.package_path: $(grep "final_error_below" "$tmp/path.out")" ||
  { bad "scenario with model.package_path"; cat "$tmp/path.out"; }
ROS_PACKAGE_PATH="$tmp/ws" run mesh2link_env_pd_gravity.yaml env &&
  grep -q "expectations met" "$tmp/env.out" && ok "the scenario passes with ROS_PACKAGE_PATH" ||
  { bad "scenario with ROS_PACKAGE_PATH"; cat "$tmp/env.out"; }
run mesh2link_env_pd_gravity.yaml none
rc=$?
want="link 'link1': <collision> mesh 'package://mesh2link/meshes/link1.stl' not found"
if [ $rc -eq 2 ] && grep -qF "$want" "$tmp/none.out" && [ ! -e "$tmp/none.lcm" ]; then
  ok "without a package path the launch is refused (exit 2) naming the URI"
else bad "no package path: exit $rc"; cat "$tmp/none.out"; fi
echo "mesh robot: $passes passed, $failures failed"
[ "$failures" -eq 0 ]
