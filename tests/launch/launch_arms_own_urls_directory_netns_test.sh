#!/usr/bin/env bash
# arm-launch --arms 2 (--bus per-arm, the default): each arm's nodes on an LCM URL of their own,
# found through the directory of running arms (arm-directory on ARM_DIRECTORY of the well-known
# URL). While the run goes (lockstep pendulum, 20 s of sim time), inside its namespace:
#   - armctl --arm pendulum_1dof_1 status reads arm 1's plant and controller (their channels,
#     named in its output), found from the directory alone (no --prefix, the directory URL only);
#   - the arms are really apart: on arm 0's URL, armctl --prefix pendulum_1dof_1 hears nothing
#     (exit 3), and armctl --arm with a prefix the directory does not have is refused (exit 3)
#     naming the arms it has;
#   - a second arm-logger --all-arms records every arm's URL (and the directory) into one log.
# After the run: the launcher's log and the --all-arms log, read back by armlog, hold both arms'
# ARM_STATE and ARM_COMMAND and the ARM_DIRECTORY entries, whose two URLs differ; the launcher
# exits 0 (every arm meets the scenario's expect:) and its namespace is gone.
# The same checks in three layouts (the third argument):
#   one    every process in one namespace;
#   hosts  --hosts 3: plants, directory and logger on host 1, controllers on host 2, planners on
#          host 3, joined by a bridge (ttl=1); armctl and the second logger run on host 2;
#   relay  --relay '': controllers and planners behind arm-relay, one relay per URL (the
#          directory's and each arm's); armctl and the second logger run on the controllers' side,
#          so the directory must have crossed the relay.
# Wall clock (label wallclock): lockstep, so what is checked does not depend on scheduling; only
# when armctl gets its answers does (it retries while the run goes; no timing is asserted).
# Exit 77 (skip) without root, ip or network namespaces.
#   usage: launch_arms_own_urls_directory_netns_test.sh <source dir> <build dir> [one|hosts|relay]
mode=${3:-one}
case "$mode" in one|hosts|relay) ;; *) echo "FAIL: unknown layout '$mode' (one, hosts, relay)"; exit 2 ;; esac
. "$(dirname "$0")/launch_test_lib.sh" "${1:-}" "${2:-}" "armdir_${mode:0:1}$$"
armlog="$build/tools/armlog/armlog"
armctl_bin="$build/tools/armctl/armctl"
logger="$build/tools/arm_logger/arm-logger"
for b in "$armlog" "$armctl_bin" "$logger" "$build/tools/arm_directory/arm-directory"; do
  [ -x "$b" ] || { echo "FAIL: $b is not built (tools/build.sh)"; exit 1; }
done
pend="$src/launch/scenarios/pd_setpoint_pendulum.yaml"
ns="${base}_ns"
url="udpm://239.255.76.67:7667?ttl=0"  # the launcher's well-known URL: the directory's
layout=() client_ns="$ns"  # where armctl and the second logger run: beside the controllers
case "$mode" in
  hosts) layout=(--hosts 3); client_ns="${ns}-h2"; url="udpm://239.255.76.67:7667?ttl=1" ;;
  relay) layout=(--relay ''); client_ns="${ns}-ctl" ;;
esac
armctl() { ip netns exec "$client_ns" "$armctl_bin" "$@"; }

"$launcher" --build-dir "$build" --netns-name "$ns" "${layout[@]}" --log "$tmp/arms.lcm" \
  --progress 0 --arms 2 --duration 20 --start-timeout 60 "$pend" >"$tmp/launch.out" 2>"$tmp/launch.err" &
launch_pid=$!

# armctl --arm: retried while the run goes (the namespace, the directory and the nodes come up
# in turn; a busy machine may take seconds).
up=0
while kill -0 "$launch_pid" 2>/dev/null; do
  if armctl --lcm-url "$url" --arm pendulum_1dof_1 --timeout 2 status >"$tmp/status.out" 2>&1; then
    up=1; break
  fi
  sleep 0.2
done
if [ $up -eq 1 ]; then
  ok "armctl --arm pendulum_1dof_1 status answers"
  grep -q "^pendulum_1dof_1/ARM_STATE: plant session" "$tmp/status.out" &&
    grep -q "^pendulum_1dof_1/CONTROLLER_STATUS: controller session" "$tmp/status.out" &&
    ! grep -q "pendulum_1dof_0" "$tmp/status.out" &&
    ok "armctl --arm reads arm 1's plant and controller, nothing of arm 0" ||
    { bad "armctl --arm status does not show arm 1 alone"; cat "$tmp/status.out"; }
  # where arm 0 is, from the launcher's own words: its first per-arm URL
  url0=$(sed -n "s/.*each on its own LCM URL (\([^ ]*\) \.\. .*/\1/p" "$tmp/launch.err" | head -n 1)
  if [ -n "$url0" ] && [ "$url0" != "$url" ]; then
    armctl --lcm-url "$url0" --prefix pendulum_1dof_1 --timeout 1 status >"$tmp/cross.out" 2>&1
    rc=$?
    [ $rc -eq 3 ] && ok "on arm 0's URL ($url0) arm 1 is not heard (exit 3)" ||
      { bad "armctl on arm 0's URL for arm 1: exit $rc (want 3: nothing answers)"; cat "$tmp/cross.out"; }
  else
    bad "the launcher did not say the arms' own URLs"; cat "$tmp/launch.err"
  fi
  armctl --lcm-url "$url" --arm no_such_arm --timeout 2 status >"$tmp/nosuch.out" 2>&1
  rc=$?
  [ $rc -eq 3 ] && grep -q "has no arm 'no_such_arm'; its 2 arm(s): pendulum_1dof_0, pendulum_1dof_1" "$tmp/nosuch.out" &&
    ok "armctl --arm no_such_arm: exit 3, naming the arms the directory has" ||
    { bad "armctl --arm no_such_arm: exit $rc"; cat "$tmp/nosuch.out"; }
  ip netns exec "$client_ns" "$logger" -q --lcm-url "$url" --all-arms --duration 1.5 "$tmp/all.lcm" 2>"$tmp/all.err" &&
    ok "arm-logger --all-arms recorded for 1.5 s" || { bad "arm-logger --all-arms failed"; cat "$tmp/all.err"; }
else
  bad "armctl --arm pendulum_1dof_1 status never answered"; cat "$tmp/status.out" "$tmp/launch.err"
fi

wait "$launch_pid"
rc=$?
launch_pid=""
[ $rc -eq 0 ] && ok "launcher exit 0" || { bad "launcher exit $rc"; cat "$tmp/launch.out" "$tmp/launch.err"; }
[ -z "$(ours)" ] && ok "the launcher's namespaces are removed" || bad "namespaces left behind: $(ours | tr '\n' ' ')"
if [ "$mode" = relay ]; then
  grep -q "3 arm-relays (one per LCM URL)" "$tmp/launch.err" &&
    ok "behind --relay: one arm-relay per URL (the directory's and the two arms')" ||
    { bad "the launcher did not start 3 relays"; cat "$tmp/launch.err"; }
fi
# the kernel's UDP counters of the plants' namespace: it received the run's datagrams
recv=$(sed -n "s/.*UDP in namespace ${ns}[^:]*: \([0-9]*\) datagrams received, [0-9]* dropped for a full receive buffer.*/\1/p" \
  "$tmp/launch.err" | head -n 1)
[ -n "$recv" ] && [ "$recv" -gt 1000 ] &&
  ok "the launcher says its namespace's UDP counts ($recv datagrams received)" ||
  { bad "no 'UDP in namespace' line with more than 1000 datagrams received"; grep UDP "$tmp/launch.err"; }
grep -q "plants: 2 arms x 20 s of sim time in .* sim s per wall s in all" "$tmp/launch.err" &&
  ok "the launcher says the plants' aggregate rate" || bad "no aggregate line from the launcher"

# Both logs, read back by armlog: both arms' channels and the directory.
for log in "$tmp/arms.lcm" "$tmp/all.lcm"; do
  [ -f "$log" ] || { bad "$log was not written"; continue; }
  "$armlog" info "$log" >"$tmp/info" 2>&1 || { bad "armlog info $log failed"; cat "$tmp/info"; continue; }
  missing=""
  for ch in pendulum_1dof_0/ARM_STATE pendulum_1dof_1/ARM_STATE pendulum_1dof_0/ARM_COMMAND \
            pendulum_1dof_1/ARM_COMMAND ARM_DIRECTORY; do
    grep -q "$ch" "$tmp/info" || missing="$missing $ch"
  done
  [ -z "$missing" ] && ok "$(basename "$log"): armlog info lists both arms' states and commands and ARM_DIRECTORY" ||
    { bad "$(basename "$log"): armlog info lacks$missing"; cat "$tmp/info"; }
  "$armlog" csv "$log" --channel ARM_DIRECTORY --fields prefix,lcm_url -o "$tmp/dir.csv" 2>"$tmp/csv.err" ||
    { bad "armlog csv ARM_DIRECTORY ($(basename "$log")) failed: $(cat "$tmp/csv.err")"; continue; }
  n=$(tail -n +2 "$tmp/dir.csv" | sort -u | wc -l)
  urls=$(tail -n +2 "$tmp/dir.csv" | sort -u | cut -d, -f2 | sort -u | wc -l)
  [ "$n" -eq 2 ] && [ "$urls" -eq 2 ] &&
    ok "$(basename "$log"): the directory has the 2 arms on 2 different URLs" ||
    { bad "$(basename "$log"): directory entries: $(tail -n +2 "$tmp/dir.csv" | sort -u | tr '\n' ' ')"; }
done

echo "$passes passed, $failures failed"
[ $failures -eq 0 ]
