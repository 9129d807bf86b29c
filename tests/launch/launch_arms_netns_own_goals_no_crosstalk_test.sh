#!/usr/bin/env bash
# arm-launch --arms 4: four arms in one network namespace, as separate processes (4 arm-plants,
# 4 arm-controllers, 4 arm-planners, one arm-logger), each on its own channel prefix
# (pendulum_1dof_0 .. _3) and, with the default --bus per-arm, its own LCM URL. Arms 0-2 get their own set points
# (--arm-set-point I:q), arm 3 keeps the scenario's (0 rad). Checked from the log, not from the
# launcher's word:
#   - each arm ends at its own goal: |q - q_set| < 1e-3 rad at the last state (the scenario's own
#     final_error_below; in theory the error is ~2e-6 x the start error at 3 s, see the file);
#     the goals are 0.3 rad and more apart, so an arm that followed another's commands fails;
#   - no cross-talk: in every plant's states, each step was commanded by one controller session
#     only (last_command_sender_id), that session is the sender of that arm's ARM_COMMAND, and
#     the four sessions are distinct; each arm's ARM_COMMAND channel has exactly one sender;
#   - the launcher exits 0 (every arm meets the scenario's expect:, arms 0-2 with final_error_below
#     against their own set points) and prints a summary per arm; its namespace is gone afterwards.
# 4 arms and not 16: 16 x 3 processes are slow on 2 shared cores (and were much slower on one
# shared group, where every process receives every datagram; bench/RESULTS.md). The in-process
# 16-arm test is memq://.
# Wall clock (label wallclock): the arms run in lockstep, so the goals and the cross-talk checks
# do not depend on scheduling; only the run's length does.
# Exit 77 (skip) without root, ip or network namespaces.
#   usage: launch_arms_netns_own_goals_no_crosstalk_test.sh <source dir> <build dir>
. "$(dirname "$0")/launch_test_lib.sh" "$@" "armhosts_a$$"
armlog="$build/tools/armlog/armlog"
[ -x "$armlog" ] || { echo "FAIL: $armlog is not built (cmake --build $build --target armlog)"; exit 1; }
pend="$src/launch/scenarios/pd_setpoint_pendulum.yaml"

start=$(date +%s%N)
"$launcher" --build-dir "$build" --netns-name "${base}_ns" --log "$tmp/arms.lcm" --progress 0 --arms 4 \
  --arm-set-point 0:0.3 --arm-set-point 1:-0.4 --arm-set-point 2:0.8 "$pend" >"$tmp/arms.out" 2>"$tmp/arms.err"
rc=$?
if [ $rc -eq 0 ]; then ok "launcher exit 0 ($(( ($(date +%s%N) - start) / 1000000 )) ms)"
else bad "launcher exit $rc"; cat "$tmp/arms.out" "$tmp/arms.err"; fi
ip netns list | awk '{print $1}' | grep -q "^${base}_ns$" && bad "namespace ${base}_ns left behind" ||
  ok "namespace ${base}_ns removed"
for i in 0 1 2 3; do
  grep -q "^arm-launch: arm $i (prefix pendulum_1dof_$i)" "$tmp/arms.err" || bad "no summary for arm $i"
done
grep -q "scenario pd_setpoint_pendulum: all .* expectations met" "$tmp/arms.out" &&
  ok "arm 3 (the scenario's set point): its report meets the scenario's expect:" ||
  { bad "arm 3's report does not meet the scenario's expect:"; cat "$tmp/arms.out"; }
for i in 0 1 2; do
  grep -q "^arm $i (pendulum_1dof_$i): all [0-9]* expectations met" "$tmp/arms.out" ||
    { bad "the launcher's summary of arm $i does not meet the expectations"; cat "$tmp/arms.out"; }
done

"$armlog" csv "$tmp/arms.lcm" --channel 'pendulum_1dof_[0-9]/ARM_STATE' \
  --fields @channel,sender_id,step_count,last_command_sender_id,q -o "$tmp/states.csv" 2>"$tmp/csv.err" ||
  bad "armlog csv (states) failed: $(cat "$tmp/csv.err")"
"$armlog" csv "$tmp/arms.lcm" --channel 'pendulum_1dof_[0-9]/ARM_COMMAND' \
  --fields @channel,sender_id -o "$tmp/commands.csv" 2>"$tmp/csv.err" ||
  bad "armlog csv (commands) failed: $(cat "$tmp/csv.err")"

python3 - "$tmp/states.csv" "$tmp/commands.csv" <<'EOF'
import sys
goals = {0: 0.3, 1: -0.4, 2: 0.8, 3: 0.0}  # arm 3: the scenario's set_point
tolerance = 1e-3  # [rad] the scenario's final_error_below
fail = 0
last, plants, commanders = {}, {}, {}
with open(sys.argv[1]) as f:
    f.readline()
    for line in f:
        ch, sender, step, cmd_sender, q = line.strip().split(",")
        arm = int(ch.split("/")[0].rsplit("_", 1)[1])
        plants.setdefault(arm, set()).add(sender)
        if cmd_sender != "0":  # 0: no command yet (the first state)
            commanders.setdefault(arm, set()).add(cmd_sender)
        last[arm] = (int(step), float(q))
senders = {}
with open(sys.argv[2]) as f:
    f.readline()
    for line in f:
        ch, sender = line.strip().split(",")
        senders.setdefault(int(ch.split("/")[0].rsplit("_", 1)[1]), set()).add(sender)
for arm, goal in sorted(goals.items()):
    if arm not in last:
        print("FAIL: arm %d: no state in the log" % arm); fail = 1; continue
    step, q = last[arm]
    if step < 2850:  # 3 s at 1 ms; the logger may drop the last few states, not the last 5 %
        print("FAIL: arm %d: the last logged state is at step %d of 3000 (the logger lost the end)" % (arm, step)); fail = 1
    err = abs(q - goal)
    others = [a for a, g in goals.items() if a != arm and abs(q - g) < tolerance]
    if err < tolerance:
        print("ok: arm %d ends at its own goal %.1f rad: |q - q_set| = %.2g rad (step %d)" % (arm, goal, err, step))
    else:
        print("FAIL: arm %d ends at q = %.6g rad, %.3g rad from its goal %.1f%s" % (
            arm, q, err, goal, "; it is at arm %s's goal (cross-talk)" % others if others else ""))
        fail = 1
    if len(plants[arm]) != 1:
        print("FAIL: arm %d: %d plant sessions publish its states (%s)" % (arm, len(plants[arm]), plants[arm])); fail = 1
    if len(senders.get(arm, ())) != 1:
        print("FAIL: arm %d: its ARM_COMMAND has %d senders %s (want its own controller only)"
              % (arm, len(senders.get(arm, ())), sorted(senders.get(arm, ())))); fail = 1
    elif commanders.get(arm) != senders[arm]:
        print("FAIL: arm %d: its plant applied commands of sessions %s, its controller is %s"
              % (arm, sorted(commanders.get(arm, ())), sorted(senders[arm]))); fail = 1
    else:
        print("ok: arm %d: every step commanded by its own controller (session %s) only" % (arm, next(iter(senders[arm]))))
ids = [next(iter(s)) for s in senders.values() if len(s) == 1]
if len(set(ids)) != len(ids) or len(ids) != 4:
    print("FAIL: the controllers' sessions are not four distinct ones: %s" % ids); fail = 1
else:
    print("ok: four distinct controller sessions, one per arm")
sys.exit(fail)
EOF
[ $? -eq 0 ] && passes=$((passes + 1)) || failures=$((failures + 1))

echo "$passes passed, $failures failed"
[ $failures -eq 0 ]
