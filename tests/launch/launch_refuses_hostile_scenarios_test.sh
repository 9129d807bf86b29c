#!/usr/bin/env bash
# arm-launch on hostile scenario files: each is refused before any process starts, with exit 2
# and a line naming the file and what to change.
#   - name: "../x": the name is the default log's file name; "../../../../elsewhere/x" wrote the
#     log outside <build>/runs. Refused naming key 'name'; nothing is written.
#   - a robot whose URDF has a kinematic loop: arm-scenario check died with SIGSEGV and arm-launch
#     printed nothing. Refused naming the URDF and the joint.
#   - initial_q outside a joint's range: passed check, then arm-plant failed at start (exit 3)
#     naming a flag (--initial-q) nobody passed. Refused by check naming 'initial_q[1]'.
#   - a key given twice: yaml-cpp read the first silently. Refused naming the key and both lines.
# No process starts (every case is refused by arm-scenario check), so no namespace is made.
#   usage: launch_refuses_hostile_scenarios_test.sh <source dir> <build dir>
set -u
src=${1:?usage: $0 <source dir> <build dir>}
build=${2:?usage: $0 <source dir> <build dir>}
launch="$src/launch/arm-launch"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
passes=0 failures=0
ok() { passes=$((passes + 1)); echo "ok: $*"; }
bad() { failures=$((failures + 1)); echo "FAIL: $*"; }
# expect <regex> <name> <scenario file>: exit 2, the regex in the output
expect() {
  local pattern=$1 name=$2 file=$3
  timeout 60 python3 "$launch" --build-dir "$build" --memq "$file" >"$tmp/out" 2>&1
  local rc=$?
  if [ "$rc" -eq 2 ] && grep -Eq -- "$pattern" "$tmp/out"; then ok "$name (exit $rc)"
  else bad "$name: exit $rc (expected 2), output:"; sed 's/^/  /' "$tmp/out"; fi
}
head="robot: planar_2link
clock: lockstep
duration: 0.1
"
# The log would have gone to <build>/runs/../<probe>.lcm, i.e. <build>/<probe>.lcm.
probe="hostile_name_probe_$$"
printf '%sname: "../%s"\n' "$head" "$probe" >"$tmp/name.yaml"
expect "name.yaml: key 'name': '../$probe' is not a plain file name" \
  "a name with a path is refused" "$tmp/name.yaml"
[ ! -e "$build/$probe.lcm" ] || { bad "the log was written outside <build>/runs"; rm -f "$build/$probe.lcm"; }

cp "$src/launch/robots/planar_2link.yaml" "$tmp/loop_robot.yaml"
sed -i 's|urdf: planar_2link.urdf|urdf: loop.urdf|' "$tmp/loop_robot.yaml"
sed 's|</robot>|<joint name="back" type="fixed"><parent link="link2"/><child link="link1"/></joint></robot>|' \
  "$src/launch/robots/planar_2link.urdf" >"$tmp/loop.urdf"
printf 'robot: loop_robot.yaml\nclock: lockstep\nduration: 0.1\n' >"$tmp/loop.yaml"
expect "loop.urdf: joint '(back|joint1|joint2)' makes a kinematic loop" \
  "a URDF with a kinematic loop is refused naming the joint" "$tmp/loop.yaml"

printf '%sinitial_q: [0.1, 4.0]\n' "$head" >"$tmp/range.yaml"
expect "range.yaml: key 'initial_q\[1\]': 4 rad is outside joint 'joint2''s range" \
  "initial_q outside the joint range is refused by check" "$tmp/range.yaml"

printf '%sduration: 0.2\n' "$head" >"$tmp/twice.yaml"
expect "twice.yaml: key 'duration' is given twice \(lines 3 and 4\)" \
  "a key given twice is refused" "$tmp/twice.yaml"
echo "arm-launch on hostile scenarios: $passes passed, $failures failed"
[ "$failures" -eq 0 ]
