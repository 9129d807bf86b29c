#!/usr/bin/env bash
# The launcher end to end: every shipped scenario (launch/scenarios/*.yaml) runs as separate
# processes (arm-plant, arm-controller, lcm-logger) over udpm:// in a network namespace the
# launcher creates; the launcher must exit 0 and remove its namespace, and this test then checks
# the scenario's expect: section itself from the log (arm-scenario report). Also: the flagship
# over memq:// (one process), a run stopped by SIGINT (exit 130, namespace and processes gone),
# and a run whose controller is killed (the launcher names it with its status and exits 3).
# Exit 77 (skip) when network namespaces are unavailable (not root, no ip) or lcm-logger is
# missing. Every namespace of this test is deleted on exit.
#   usage: launch_scenarios_netns_test.sh <source dir> <build dir>
set -u
src=${1:?usage: $0 <source dir> <build dir>}
build=${2:?usage: $0 <source dir> <build dir>}
skip() { echo "SKIP: $*"; exit 77; }
[ "$(id -u)" -eq 0 ] || skip "not running as root (network namespaces need it)"
command -v ip >/dev/null 2>&1 || skip "'ip' (iproute2) is not installed"
command -v lcm-logger >/dev/null 2>&1 || skip "lcm-logger (liblcm-bin) is not installed"
ip netns add "armlaunch_probe_$$" 2>/dev/null || skip "ip netns add is refused here"
ip netns del "armlaunch_probe_$$"

tmp=$(mktemp -d)
base="armlaunch_t$$"
launch_pid=""
cleanup() {
  [ -n "$launch_pid" ] && kill -TERM "$launch_pid" 2>/dev/null && wait "$launch_pid" 2>/dev/null
  for ns in $(ip netns list | awk '{print $1}' | grep "^$base" || true); do ip netns del "$ns"; done
  rm -rf "$tmp"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

launcher="$src/launch/arm-launch"
report="$build/launch/sim/arm-scenario"
passes=0 failures=0
ok() { passes=$((passes + 1)); echo "ok: $*"; }
bad() { failures=$((failures + 1)); echo "FAIL: $*"; }
ns_gone() { ! ip netns list | awk '{print $1}' | grep -qx "$1"; }

n=0
for scenario in "$src"/launch/scenarios/*.yaml; do
  name=$(basename "$scenario" .yaml); n=$((n + 1)); ns="${base}_$n"
  start=$(date +%s%N)
  "$launcher" --build-dir "$build" --netns-name "$ns" --log "$tmp/$name.lcm" --progress 0 "$scenario" \
    >"$tmp/$name.out" 2>"$tmp/$name.err"
  rc=$?
  secs=$(( ($(date +%s%N) - start) / 1000000 ))
  if [ $rc -eq 0 ]; then ok "$name: launcher exit 0 (${secs} ms)"; else
    bad "$name: launcher exit $rc"; cat "$tmp/$name.out" "$tmp/$name.err"; fi
  ns_gone "$ns" && ok "$name: namespace $ns removed" || bad "$name: namespace $ns left behind"
  # The outcome, from the log, by this test (not the launcher's word for it).
  if "$report" report "$scenario" "$tmp/$name.lcm" >"$tmp/$name.report"; then
    ok "$name: $(tail -n 1 "$tmp/$name.report")"
  else
    bad "$name: expectations not met in the log"; cat "$tmp/$name.report"
  fi
  grep -q "lost" "$tmp/$name.report" || bad "$name: the report has no per-channel table"
done
[ $n -ge 5 ] && ok "$n shipped scenarios" || bad "only $n shipped scenarios"

# The flagship with both nodes in one process.
flag="$src/launch/scenarios/hotswap_panda.yaml"
if "$launcher" --build-dir "$build" --memq --log "$tmp/memq.lcm" "$flag" >"$tmp/memq.out" 2>&1 &&
   "$report" report "$flag" "$tmp/memq.lcm" >/dev/null; then ok "flagship over memq://: expectations met"; else
  bad "flagship over memq://"; cat "$tmp/memq.out"; fi

# A realtime copy of the flagship for the interruption tests (it runs 6 s of wall time).
sed 's/^clock: lockstep/clock: realtime/' "$flag" >"$tmp/realtime.yaml"

# SIGINT (Ctrl-C) mid-run: exit 130, namespace removed, no process of the run left.
ns="${base}_int"
"$launcher" --build-dir "$build" --netns-name "$ns" --log "$tmp/int.lcm" "$tmp/realtime.yaml" \
  >"$tmp/int.out" 2>&1 &
launch_pid=$!
sleep 2
kill -INT "$launch_pid"; wait "$launch_pid"; rc=$?; launch_pid=""
[ $rc -eq 130 ] && ok "SIGINT: launcher exit 130" || { bad "SIGINT: launcher exit $rc"; cat "$tmp/int.out"; }
ns_gone "$ns" && ok "SIGINT: namespace removed" || bad "SIGINT: namespace $ns left behind"
if pgrep -f "$tmp/realtime.yaml" >/dev/null || pgrep -f "$tmp/int.lcm" >/dev/null; then
  bad "SIGINT: a process of the run is still there"; else ok "SIGINT: every process stopped"; fi
grep -q "arm-plant: .* steps" "$tmp/int.out" && ok "SIGINT: the plant printed its summary" ||
  bad "SIGINT: no plant summary"

# A controller that dies: the launcher says which, with its status, stops the rest, exits 3.
ns="${base}_die"
"$launcher" --build-dir "$build" --netns-name "$ns" --log "$tmp/die.lcm" "$tmp/realtime.yaml" \
  >"$tmp/die.out" 2>&1 &
launch_pid=$!
for _ in $(seq 50); do pid=$(pgrep -f "arm-controller --scenario $tmp/realtime.yaml" | head -n 1); [ -n "$pid" ] && break; sleep 0.1; done
sleep 1
[ -n "$pid" ] && kill -KILL "$pid"
wait "$launch_pid"; rc=$?; launch_pid=""
[ $rc -eq 3 ] && ok "dead controller: launcher exit 3" || bad "dead controller: launcher exit $rc"
grep -q "arm-controller died (killed by SIGKILL)" "$tmp/die.out" && ok "dead controller: named with its status" ||
  { bad "dead controller: not reported"; cat "$tmp/die.out"; }
ns_gone "$ns" && ok "dead controller: namespace removed" || bad "dead controller: namespace $ns left behind"
pgrep -f "$tmp/realtime.yaml" >/dev/null && bad "dead controller: the plant is still running" ||
  ok "dead controller: the rest stopped"

echo "$passes passed, $failures failed"
[ $failures -eq 0 ]
