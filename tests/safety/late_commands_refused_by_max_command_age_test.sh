#!/usr/bin/env bash
# Late commands (docs/safety.md, promise 7): a command answering a state the plant published
# more than --max-command-age A ago (default 20 ms in realtime, passed here because safety_lib.sh
# runs the other fault tests without the limit) is refused REASON_STALE on
# state_seq, and being refused it does not feed the watchdog. Before the rule, every command
# delayed 200 ms by a relay was applied and the arm swung at its torque limits (150 N m).
# Setup: plant (namespace A) and controller (namespace B) joined by one arm-relay both ways that
# delays every ARM_COMMAND by D (the other channels pass unchanged); two runs of 2 s:
#   D = 0.2 s: every command is late. The plant never leaves its start fallback (0 re-arms, no
#     command applied), refuses the commands as late (at least half of those its logger saw: the
#     plant's receive queue may drop some on a loaded machine, and the last 0.2 s of commands
#     are still in the relay when it stops), and its torque stays the fallback's;
#   D = 0.005 s: below A, so the loop runs: the controller arms the plant (>= 1 re-arm). On a
#     loaded machine the controller itself can fall more than A behind (it answers states from
#     its queue late), and then its commands are rightly refused too: this run is checked only
#     when the median age of the answered states at send time is below 10 ms.
# Checked from the plant side's log (safety_check plant: its invariants, re-arms, refusals, the
# largest |tau_applied|). Tolerance for the torque: the fallback (kp 20, kd 4, plus gravity,
# tests/safety/safety_2link.yaml) holds the arm at rest where it starts (q = 0, hanging, where
# gravity needs no torque), so its torque stays near 0 (measured 0.000 N m); 50 N m bounds it
# with room and is far below the 150 N m limit the late commands reached (measured before the
# rule: 150.000 N m, 1 re-arm, 0 of 1786 commands refused).
#   usage: late_commands_refused_by_max_command_age_test.sh <build dir>
# shellcheck source=safety_lib.sh
. "$(dirname "$0")/safety_lib.sh" "${1:?usage: $0 <build dir>}" lateage
run() {  # run <name> <delay>
  local name=$1 delay=$2
  start_logger a "$tmp/$name.a.lcm"; local la=$last_pid
  start_relay "$name" --both-ways --rule "$prefix/ARM_COMMAND:delay=$delay"; local relay=$last_pid
  start_controller "$name.ctl"; local ctl=$last_pid
  start_plant "$name.plant" --duration 2.0 --max-command-age 0.02; local plant=$last_pid
  wait "$plant"; local rc=$?
  [ $rc -eq 0 ] || bad "$name: arm-plant exit $rc: $(tail -n 2 "$tmp/$name.plant.err")"
  stop_pid "$ctl"; stop_pid "$relay"
  stop_logger "$la"
}
run late 0.2
echo "commands delayed 0.2 s:"
if check plant "$tmp/late.a.lcm" --prefix "$prefix"; then ok "plant: invariants hold"; else bad "plant: invariant violated"; fi
rearms=$(val rearms) late=$(val refused_late) arrivals=$(val command_arrivals) tau=$(val max_abs_tau_applied)
[ "$rearms" = 0 ] && ok "never armed: the plant stayed in its fallback" ||
  bad "the plant was armed $rearms time(s) by late commands"
[ "${arrivals:-0}" -gt 500 ] && [ $((${late:-0} * 2)) -ge "$arrivals" ] &&
  ok "$late of $arrivals logged commands refused as late (REASON_STALE on state_seq)" ||
  bad "late refusals ${late:-0} of ${arrivals:-0} command arrivals"
awk -v t="$tau" 'BEGIN { exit !(t < 50) }' && ok "largest |tau_applied| $tau N m (the fallback's; < 50 N m)" ||
  bad "largest |tau_applied| $tau N m: late commands moved the arm"
grep -q "commands answering a state older than 0.020 s refused" "$tmp/late.plant.err" &&
  ok "the plant's banner names the limit (0.020 s, the default)" || bad "banner: $(head -n 1 "$tmp/late.plant.err")"
run prompt 0.005
echo "commands delayed 5 ms:"
if check plant "$tmp/prompt.a.lcm" --prefix "$prefix"; then ok "plant: invariants hold"; else bad "plant: invariant violated"; fi
rearms=$(val rearms) lag=$(val command_age_p50)
# (the controller's own lag: the median age of the states it answered when it sent the answer;
# on a loaded machine it can exceed A by itself, and then its commands are rightly late too)
if awk -v l="${lag:-1}" 'BEGIN { exit !(l < 0.01) }'; then
  [ "${rearms:-0}" -ge 1 ] && ok "armed ($rearms re-arms; $(val refused_late) commands late; controller lag $lag s)" ||
    bad "never armed with 5 ms of delay and $lag s of controller lag: $(grep refused "$tmp/check.out" | tr '\n' ' ')"
else
  echo "not checked: the controller itself answered states ${lag:-?} s old (median; the machine is too loaded for A = 0.02 s): $(val refused_late) commands late, $rearms re-arms"
fi
finish
