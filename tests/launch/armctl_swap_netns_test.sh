#!/usr/bin/env bash
# armctl on a running system: the launcher runs a realtime scenario (planar_2link, pd_gravity,
# 4 s) in a network namespace; armctl, inside that namespace, reads the status, asks for a swap
# to computed_torque at t = 2.0 s (select --at), and the log shows the swap at that time (the
# scenario's expect: swaps, checked by this test with arm-scenario report). Also: laws, a refused
# selection (reason printed, exit 1), a planning request to arm-planner (goal --plan-only, a bad
# method, a malformed goal), pause / step / resume,
# set-point, and the timeout error naming the channel when nothing answers (exit 3).
# Wall clock (label wallclock): realtime. Strict: armctl's answers, and the swap at 2.0 s within
# 20 ms (the controller handles every state in order and applies the selection at the first one
# at or after 2.0 s, so a node that is scheduled late does not move it). Not its subject: the
# watchdog. A node not scheduled for the plant's watchdog timeout (0.1 s) on a busy machine trips
# it as designed; up to one such trip a second is accepted when each is left by a re-arm (expect:
# recoverable_watchdog_trips; the commands the re-arm rule refuses then are not refusals here).
# Exit 77 (skip) without network namespaces. The namespace is always deleted.
#   usage: armctl_swap_netns_test.sh <source dir> <build dir>
set -u
src=${1:?usage: $0 <source dir> <build dir>}
build=${2:?usage: $0 <source dir> <build dir>}
skip() { echo "SKIP: $*"; exit 77; }
[ "$(id -u)" -eq 0 ] || skip "not running as root (network namespaces need it)"
command -v ip >/dev/null 2>&1 || skip "'ip' (iproute2) is not installed"

tmp=$(mktemp -d)
ns="armctl_t$$"
url="udpm://239.255.76.67:7667?ttl=0"
launch_pid=""
cleanup() {
  [ -n "$launch_pid" ] && kill -TERM "$launch_pid" 2>/dev/null && wait "$launch_pid" 2>/dev/null
  ip netns del "$ns" 2>/dev/null
  rm -rf "$tmp"
}
trap cleanup EXIT
trap 'exit 130' INT TERM
passes=0 failures=0
ok() { passes=$((passes + 1)); echo "ok: $*"; }
bad() { failures=$((failures + 1)); echo "FAIL: $*"; }
armctl() { ip netns exec "$ns" "$build/tools/armctl/armctl" --lcm-url "$url" "$@"; }

cat >"$tmp/swap.yaml" <<'YAML'
# armctl's test: the swap comes from armctl select --at 2.0, not from an event.
name: armctl_swap
cites: "Koditschek (1987), Theorem 3 (eq. 20), then eq. 32"
robot: planar_2link
clock: realtime
duration: 4.0
initial_q: [0.3, -0.2]
plant: {motors: false, friction: false, fallback: {kp: 30.0, kd: 3.0}}
controller:
  law: pd_gravity
  gains: {kp: [20, 10], kd: [3, 0.5]}
  set_point: [0.6, -0.4]
  state_timeout: 0.5
expect:
  swaps: [{at: 2.0, law: computed_torque}]
  swap_window: 0.02      # [s] realtime: the state at 2.0 s +- scheduling; armctl converts sim to wall time
  max_refusals: 1        # the one refused selection below
  # A node not scheduled for the watchdog's timeout (a busy machine) trips it as designed; this
  # test is about armctl, so up to one trip a second of the run is accepted, each left by a
  # re-arm (the commands the re-arm rule refuses are then not counted above; two were seen in
  # one run beside a CPU hog and other builds). The watchdog is tests/safety's subject.
  recoverable_watchdog_trips: 4
YAML

"$src/launch/arm-launch" --build-dir "$build" --netns-name "$ns" --log "$tmp/swap.lcm" --progress 0 \
  "$tmp/swap.yaml" >"$tmp/launch.out" 2>&1 &
launch_pid=$!
up=0
for _ in $(seq 60); do
  # (the controller's first status may come before its first state, with no law active yet)
  if armctl --timeout 0.3 status >"$tmp/status.out" 2>&1 && grep -q ", ACTIVE law" "$tmp/status.out"; then
    up=1; break
  fi
  sleep 0.1
done
if [ $up -eq 1 ]; then ok "status answers"; cat "$tmp/status.out"; else bad "status never answered"; cat "$tmp/status.out" "$tmp/launch.out"; fi
grep -q ", ACTIVE law pd_gravity" "$tmp/status.out" && ok "status shows pd_gravity active" || bad "status: no active pd_gravity"
grep -q "planar_2link/ARM_STATE: plant session" "$tmp/status.out" && ok "status shows the plant" || bad "status: no plant line"

if out=$(armctl select computed_torque --gain kp=100 --gain kd=20 --at 2.0 2>&1); then
  ok "select --at 2.0 accepted"; echo "$out"
else bad "select --at 2.0: $out"; fi
grep -q "scheduled for t = 2 s" <<<"$out" && ok "the controller answered SCHEDULED first" || bad "no SCHEDULED answer"
grep -q "request .* accepted" <<<"$out" && ok "then ACCEPTED" || bad "no ACCEPTED answer"

out=$(armctl select pd_gravity --gain kq=3 2>&1); rc=$?
[ $rc -eq 1 ] && grep -q "refused: .*kq" <<<"$out" && ok "a bad selection is refused with its reason: $out" ||
  bad "bad selection: rc $rc: $out"
out=$(armctl goal 0,0.3,0.4 --obstacle sphere:0,0.25,0.5,0.05 --plan-only 2>&1); rc=$?
[ $rc -eq 0 ] && grep -q "not executed" <<<"$out" && ok "goal --plan-only: arm-planner answered: $out" ||
  bad "goal --plan-only: rc $rc: $out"
out=$(armctl goal 0,0.3,0.4 --method no_such_method 2>&1); rc=$?
[ $rc -eq 1 ] && grep -q "unknown method" <<<"$out" && ok "a bad planning request fails with its reason" ||
  bad "goal with a bad method: rc $rc: $out"
out=$(armctl goal 0,0.3 2>&1); rc=$?
[ $rc -eq 2 ] && ok "goal with two coordinates is a usage error" || bad "goal 0,0.3: rc $rc: $out"
out=$(armctl laws pd_gravity 2>&1)
grep -q "kp .*matrix" <<<"$out" && ok "laws lists parameters" || bad "laws: $out"

out=$(armctl pause 2>&1) && grep -q "PAUSED" <<<"$out" && ok "pause: $out" || bad "pause: $out"
out=$(armctl step 5 2>&1) && ok "step 5: $out" || bad "step: $out"
out=$(armctl resume 2>&1) && ok "resume: $out" || bad "resume: $out"
out=$(armctl set-point 0.5,-0.3 2>&1) && ok "set-point: $out" || bad "set-point: $out"

out=$(armctl --prefix nosuch --timeout 0.3 status 2>&1); rc=$?
[ $rc -eq 3 ] && grep -q "nosuch/ARM_STATE" <<<"$out" && ok "silence: exit 3 naming the channel: $out" ||
  bad "silence: rc $rc: $out"

wait "$launch_pid"; rc=$?; launch_pid=""
[ $rc -eq 0 ] && ok "launcher exit 0 (its expectations met)" || { bad "launcher exit $rc"; cat "$tmp/launch.out"; }
ip netns list | awk '{print $1}' | grep -qx "$ns" && bad "namespace $ns left behind" || ok "namespace removed"
if "$build/launch/sim/arm-scenario" report "$tmp/swap.yaml" "$tmp/swap.lcm" >"$tmp/report.out"; then
  ok "the log shows the swap at the requested time: $(grep 'swaps \[' "$tmp/report.out")"
else bad "report"; cat "$tmp/report.out"; fi

echo "$passes passed, $failures failed"
[ $failures -eq 0 ]
