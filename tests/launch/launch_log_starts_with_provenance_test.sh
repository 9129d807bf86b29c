#!/usr/bin/env bash
# A launcher run's log says what ran: its first event is <prefix>/PROVENANCE (provenance_t) with
# the scenario's name, absolute path, SHA-256 (computed here by python3's hashlib, not by the
# project) and text, the robot file's path and SHA-256, and the project version of the top
# CMakeLists.txt; `armlog info` prints it, the launcher's summary names the build, and
# tools/python/arm_logs reads it (Log.provenance()). --memq (arm-sim writes the log) always;
# --netns (arm-logger --scenario writes it) when this runs as root with network namespaces,
# else that half is skipped and said so. A short lockstep run (0.2 s of sim time, expectations
# not checked: --ignore-expect), so nothing here depends on timing.
#   usage: launch_log_starts_with_provenance_test.sh <source dir> <build dir>
set -u
src=${1:?usage: $0 <source dir> <build dir>}
build=${2:?usage: $0 <source dir> <build dir>}
launcher="$src/launch/arm-launch"
armlog="$build/tools/armlog/armlog"
scenario="$src/launch/scenarios/pd_setpoint_pendulum.yaml"
tmp=$(mktemp -d)
ns=""
cleanup() {
  [ -n "$ns" ] && ip netns del "$ns" 2>/dev/null
  rm -rf "$tmp"
}
trap cleanup EXIT
passes=0 failures=0
ok() { passes=$((passes + 1)); echo "ok: $*"; }
bad() { failures=$((failures + 1)); echo "FAIL: $*"; }
version=$(sed -n 's/^project([^ ]* VERSION \([^ )]*\).*/\1/p' "$src/CMakeLists.txt")
sha=$(python3 -c 'import hashlib, sys; print(hashlib.sha256(open(sys.argv[1], "rb").read()).hexdigest())' "$scenario")
robot_sha=$(python3 -c 'import hashlib, sys; print(hashlib.sha256(open(sys.argv[1], "rb").read()).hexdigest())' \
  "$src/launch/robots/pendulum_1dof.yaml")
abs=$(python3 -c 'import os, sys; print(os.path.abspath(sys.argv[1]))' "$scenario")

# check <mode name> <log> <launcher output> <writer>
check() {
  local mode=$1 log=$2 out=$3 writer=$4
  first=$(python3 - "$log" <<'PY'
import struct, sys
d = open(sys.argv[1], "rb").read()
_, _, _, cl, dl = struct.unpack(">IqqII", d[:28])
print(d[28:28 + cl].decode())
PY
)
  [ "$first" = "pendulum_1dof/PROVENANCE" ] && ok "$mode: the first event is on $first" ||
    bad "$mode: the first event is on '$first', not pendulum_1dof/PROVENANCE"
  "$armlog" info "$log" >"$tmp/info" 2>&1 || { bad "$mode: armlog info failed"; cat "$tmp/info"; }
  grep -qF "written by $writer; run: arm-launch --$mode, lockstep clock" "$tmp/info" &&
    ok "$mode: armlog info names the writer and the run mode" ||
    { bad "$mode: no writer/run mode line"; cat "$tmp/info"; }
  grep -qF "  build     lyapunov-arm $version, source revision " "$tmp/info" &&
    ok "$mode: armlog info names the build ($version)" || bad "$mode: no build line"
  grep -qF "  scenario  pd_setpoint_pendulum: $abs ($(wc -c <"$scenario") bytes, sha256 $sha)" "$tmp/info" &&
    ok "$mode: armlog info gives the scenario's path and SHA-256" || bad "$mode: no scenario line"
  grep -qF "pendulum_1dof.yaml ($(wc -c <"$src/launch/robots/pendulum_1dof.yaml") bytes, sha256 $robot_sha); actuator data from the robot file" "$tmp/info" &&
    ok "$mode: armlog info gives the robot file's SHA-256" || bad "$mode: no robot line"
  grep -qF -- "---- scenario file" "$tmp/info" && bad "$mode: armlog info dumped the texts unasked"
  "$armlog" info --texts "$log" >"$tmp/texts" 2>&1
  grep -qF "$(head -n 1 "$scenario")" "$tmp/texts" && ok "$mode: --texts prints the scenario file" ||
    bad "$mode: --texts did not print the scenario file"
  grep -qF "  provenance: lyapunov-arm $version, source revision" "$out" &&
    ok "$mode: the launcher's summary names the build" || { bad "$mode: no provenance in the summary"; cat "$out"; }
  PYTHONPATH="$src/tools/python:$build/python" python3 - "$log" "$sha" "$scenario" <<'PY' &&
import sys, arm_logs
p = arm_logs.read(sys.argv[1]).provenance()
assert len(p) == 1, p
assert p[0].scenario_sha256 == sys.argv[2], p[0].scenario_sha256
assert p[0].scenario_text == open(sys.argv[3]).read()
assert p[0].actuators_assumed is False or p[0].actuators_assumed == 0
PY
    ok "$mode: tools/python/arm_logs reads the provenance" || bad "$mode: arm_logs did not read it"
}

"$launcher" --build-dir "$build" --memq --duration 0.2 --ignore-expect --progress 0 \
  --log "$tmp/memq.lcm" "$scenario" >"$tmp/memq.out" 2>&1 ||
  { bad "--memq: launcher failed"; cat "$tmp/memq.out"; }
check memq "$tmp/memq.lcm" "$tmp/memq.out" arm-sim

if [ "$(id -u)" -eq 0 ] && command -v ip >/dev/null 2>&1 && ip netns add "armprov_probe$$" 2>/dev/null; then
  ip netns del "armprov_probe$$"
  ns="armprov$$"
  "$launcher" --build-dir "$build" --netns-name "$ns" --duration 0.2 --ignore-expect --progress 0 \
    --log "$tmp/netns.lcm" "$scenario" >"$tmp/netns.out" 2>&1 ||
    { bad "--netns: launcher failed"; cat "$tmp/netns.out"; }
  check netns "$tmp/netns.lcm" "$tmp/netns.out" arm-logger
  ip netns list | awk '{print $1}' | grep -qx "$ns" && bad "--netns: namespace $ns left behind"
  ns=""
else
  echo "note: --netns half skipped (needs root and network namespaces)"
fi
echo "launch log provenance: $passes passed, $failures failed"
[ "$failures" -eq 0 ]
