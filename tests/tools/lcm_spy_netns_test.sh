#!/usr/bin/env bash
# tools/lcm-spy against a running plant, under Xvfb, inside a private network namespace (only
# `lo`, ttl=0): arm-plant (pendulum_1dof, realtime, 50 states/s) publishes on the namespace's
# bus, and LcmSpyProbe starts LCM's spy through tools/lcm-spy (--netns, --main) and reads its
# channel table through Swing's accessibility tree. Checks:
#   - with the build's arm_msgs.jar: the row pendulum_1dof/ARM_STATE shows type arm_state_t,
#     messages counted and 0 undecodable (the spy found the class by the payload's fingerprint
#     and decoded every message);
#   - the control, with lcm.jar in place of arm_msgs.jar: the same row shows no type (exit 1).
# A screenshot of each goes to ARTEFACTS (spy_arm_state.png, spy_without_types.png).
# Wall clock (label wallclock): a live bus; each wait is for a condition, bounded (60 s), none
# is timed. Exit 77 (skip) without root and `ip netns`, Xvfb, java/javac or the jar.
#   usage: lcm_spy_netns_test.sh <arm-plant> <arm_msgs.jar> <artefact dir>
set -u
plant=${1:?usage: $0 <arm-plant> <arm_msgs.jar> <artefact dir>}
jar=${2:?usage} artefacts=${3:?usage}
here=$(cd "$(dirname "$0")" && pwd)
spy="$here/../../tools/lcm-spy"

skip() { echo "SKIP: $*"; exit 77; }
# shellcheck source=../support/multicast_netns.sh
. "$here/../support/multicast_netns.sh"
require_netns_tools
command -v Xvfb >/dev/null 2>&1 || skip "Xvfb is not installed (tools/setup.sh installs xvfb)"
command -v javac >/dev/null 2>&1 || skip "javac is not installed (tools/setup.sh installs a JDK)"
[ -f "$jar" ] || skip "$jar was not built (needs a JDK and liblcm-java at configure time)"
[ -f /usr/share/java/lcm.jar ] || skip "liblcm-java is not installed"

ns="lcmspy_test_$$_${RANDOM}"
plant_pid="" xvfb_pid=""
tmp=$(mktemp -d)
cleanup() {
  for p in $plant_pid $xvfb_pid; do kill -TERM "$p" 2>/dev/null; wait "$p" 2>/dev/null; done
  ip netns del "$ns" 2>/dev/null
  rm -rf "$tmp"
}
trap cleanup EXIT
trap 'exit 130' INT TERM
make_multicast_netns "$ns" "$tmp"
url=$lcm_netns_url
mkdir -p "$artefacts"

passes=0 failures=0
ok() { passes=$((passes + 1)); echo "ok: $*"; }
bad() { failures=$((failures + 1)); echo "FAIL: $*"; }

javac -nowarn -cp /usr/share/java/lcm.jar -d "$tmp/probe" "$here/LcmSpyProbe.java" ||
  { echo "FAIL: javac LcmSpyProbe.java"; exit 1; }

# Xvfb inside the namespace (its abstract socket is per namespace), on a free display number.
ip netns exec "$ns" Xvfb -displayfd 3 -screen 0 1024x640x24 -nolisten tcp 3>"$tmp/display" \
  >"$tmp/xvfb.log" 2>&1 &
xvfb_pid=$!
for _ in $(seq 100); do [ -s "$tmp/display" ] && break; sleep 0.1; done
[ -s "$tmp/display" ] || { echo "FAIL: Xvfb did not start: $(cat "$tmp/xvfb.log")"; exit 1; }
display=":$(head -n1 "$tmp/display")"

ip netns exec "$ns" "$plant" --robot pendulum_1dof --clock realtime --rate 50 --lcm-url "$url" \
  --quiet >"$tmp/plant.log" 2>&1 &
plant_pid=$!

probe() {  # probe <jar> <png>: the probe's exit status; its output in $tmp/probe.out
  DISPLAY=$display "$spy" --netns "$ns" --lcm-url "$url" --jar "$1" --class-path "$tmp/probe" \
    --main LcmSpyProbe -- pendulum_1dof/ARM_STATE arm_state_t 60 "$2" >"$tmp/probe.out" 2>&1
}

probe "$jar" "$artefacts/spy_arm_state.png"
rc=$?
if [ $rc -eq 0 ] && grep -q "^decoded: pendulum_1dof/ARM_STATE | arm_state_t" "$tmp/probe.out"; then
  ok "lcm-spy decodes pendulum_1dof/ARM_STATE: $(grep '^decoded:' "$tmp/probe.out")"
else
  bad "lcm-spy with arm_msgs.jar (exit $rc): $(cat "$tmp/probe.out")"
fi
probe /usr/share/java/lcm.jar "$artefacts/spy_without_types.png"
rc=$?
if [ $rc -eq 1 ] && grep -q "^not decoded: pendulum_1dof/ARM_STATE" "$tmp/probe.out"; then
  ok "control: without arm_msgs.jar the row has no type: $(grep '^not decoded:' "$tmp/probe.out")"
else
  bad "control without arm_msgs.jar (exit $rc): $(cat "$tmp/probe.out")"
fi
kill -0 "$plant_pid" 2>/dev/null && ok "arm-plant ran throughout" || bad "arm-plant died: $(cat "$tmp/plant.log")"
echo "$passes passed, $failures failed"
[ $failures -eq 0 ]
