#!/usr/bin/env bash
# arm-launch --host-list: three network namespaces on a bridge (tests/support/hosts_netns.sh)
# stand in for three machines, and the host list says how to run a program on each
# ("ip netns exec <host>", where real machines would have "ssh -tt ..."). Checked:
#   - while the run goes, arm-plant and arm-logger run in host 1's namespace, arm-controller in
#     host 2's and arm-planner in host 3's (each process's /proc/PID/ns/net against the
#     namespace's), so the launcher started each where the list says;
#   - the run passes (exit 0: the scenario's expect: met through the bridge) and the log, written
#     on host 1, holds the plant's states and the controller's commands;
#   - a host list that cannot be used is refused before anything starts, naming the file, the
#     line and what is wrong (exit 2): an unknown role, a role given twice, a missing role, the
#     logger away from the plant; and a host whose command cannot run a program is named (exit 3).
# Wall clock (label wallclock): lockstep, so the outcome does not depend on scheduling; where the
# processes run is read while they run (retried; no timing is asserted).
# Exit 77 (skip) without root, ip or network namespaces.
#   usage: launch_host_list_netns_test.sh <source dir> <build dir>
. "$(dirname "$0")/launch_test_lib.sh" "$@" "armhl_t$$"
armlog="$build/tools/armlog/armlog"
[ -x "$armlog" ] || { echo "FAIL: $armlog is not built (tools/build.sh)"; exit 1; }
# shellcheck source=../support/hosts_netns.sh
. "$src/tests/support/hosts_netns.sh"
make_hosts_netns "$base" 3 "$tmp"

cat >"$tmp/hosts.txt" <<EOF
# the three stand-in machines: what runs where, and how a program is started there
$base-h1  plant,logger  ip netns exec $base-h1
$base-h2  controller    ip netns exec $base-h2
$base-h3  planner       ip netns exec $base-h3
EOF
pend="$src/launch/scenarios/pd_setpoint_pendulum.yaml"
"$launcher" --build-dir "$build" --host-list "$tmp/hosts.txt" --log "$tmp/run.lcm" --progress 0 \
  --duration 20 --start-timeout 60 "$pend" >"$tmp/launch.out" 2>"$tmp/launch.err" &
launch_pid=$!

# netns_of <program>: the namespace (of ours) that a running process of that name is in; fails
# while none is (other tests running at the same time have processes of the same names in their
# own namespaces, so only ours count; a process of this run started anywhere else is never seen
# and the run ends with "not seen" below)
netns_of() {
  local pid ino nm
  for pid in $(pgrep -x "$1"); do
    ino=$(stat -L -c %i "/proc/$pid/ns/net" 2>/dev/null) || continue
    for nm in $(ours); do
      [ "$(stat -L -c %i "/run/netns/$nm" 2>/dev/null)" = "$ino" ] && { echo "$nm"; return 0; }
    done
  done
  return 1
}
seen=0
while kill -0 "$launch_pid" 2>/dev/null; do
  p=$(netns_of arm-plant) && c=$(netns_of arm-controller) && l=$(netns_of arm-logger) &&
    q=$(netns_of arm-planner) && { seen=1; break; }
  sleep 0.1
done
if [ $seen -eq 1 ]; then
  [ "$p" = "$base-h1" ] && [ "$l" = "$base-h1" ] && [ "$c" = "$base-h2" ] && [ "$q" = "$base-h3" ] &&
    ok "plant and logger on host 1, controller on host 2, planner on host 3 (their /proc/PID/ns/net)" ||
    bad "placement: plant in $p, logger in $l, controller in $c, planner in $q"
else
  bad "the run ended before every process was seen in one of its hosts' namespaces"
  cat "$tmp/launch.err"
fi
wait "$launch_pid"
rc=$?
launch_pid=""
[ $rc -eq 0 ] && ok "launcher exit 0 (the scenario's expect: met across the bridge)" ||
  { bad "launcher exit $rc"; tail -n 30 "$tmp/launch.err"; }
grep -q "host list: udpm://239.255.76.67:7667?ttl=1; plant and arm-logger on $base-h1, controller on $base-h2, planner on $base-h3" \
  "$tmp/launch.err" && ok "the launcher says where what runs" || { bad "no placement line"; head -n 5 "$tmp/launch.err"; }
if "$armlog" info "$tmp/run.lcm" >"$tmp/info" 2>&1; then
  grep -q "pendulum_1dof/ARM_STATE" "$tmp/info" && grep -q "pendulum_1dof/ARM_COMMAND" "$tmp/info" &&
    ok "the log on host 1 holds the plant's states and the controller's commands" ||
    { bad "the log lacks states or commands"; cat "$tmp/info"; }
else
  bad "armlog info failed"; cat "$tmp/info"
fi

# Bad host lists: refused with exit 2 before anything starts, naming the line and the reason.
refused() {  # refused <what> <expected text> <file contents>
  printf '%s\n' "$3" >"$tmp/bad.txt"
  "$launcher" --build-dir "$build" --host-list "$tmp/bad.txt" --log "$tmp/bad.lcm" "$pend" >"$tmp/bad.out" 2>&1
  local r=$?
  [ $r -eq 2 ] && grep -qF "$2" "$tmp/bad.out" && ok "$1: exit 2, '$2'" ||
    { bad "$1: exit $r (want 2 and '$2')"; cat "$tmp/bad.out"; }
}
refused "an unknown role" "bad.txt:1: unknown role 'plnat'" "a plnat,logger local"
refused "a role given twice" "bad.txt:2: role 'plant' is given to host 'a' already (line 1)" \
  "$(printf 'a plant,logger local\nb plant local')"
refused "a missing role" "no host runs planner" \
  "$(printf 'a plant,logger local\nb controller local')"
refused "the logger away from the plant" "the logger must run on the plant's host ('a'), not on 'b'" \
  "$(printf 'a plant,controller,planner local\nb logger local')"
printf 'a plant,logger,planner local\nb controller ip netns exec %s-nosuch\n' "$base" >"$tmp/gone.txt"
"$launcher" --build-dir "$build" --host-list "$tmp/gone.txt" --log "$tmp/gone.lcm" "$pend" >"$tmp/gone.out" 2>&1
r=$?
[ $r -eq 3 ] && grep -q "error: host b of .*gone.txt: 'ip netns exec $base-nosuch true' ended with exit" "$tmp/gone.out" &&
  ok "a host whose command cannot run a program: exit 3, naming the host" ||
  { bad "unreachable host: exit $r"; cat "$tmp/gone.out"; }

echo "$passes passed, $failures failed"
[ $failures -eq 0 ]
