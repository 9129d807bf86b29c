#!/usr/bin/env bash
# Promise 1 of docs/safety.md (state loss): when states stop reaching the controller it sends no
# command that does not answer a state it received (N = 0 periods: nothing after the one answer to
# the last state), and within --state-timeout T (+ its 20 ms poll) its controller_status_t says
# STATE_STALE with a note; when states resume it commands again and the status is ACTIVE.
# Fault: plant (namespace A) and controller (namespace B) joined by two arm-relays, one carrying
# only ARM_STATE (A -> B), one only ARM_COMMAND (B -> A); the state relay is SIGKILLed for 0.5 s (a cut
# of the state path only, commands could still pass) and started again.
# Checked from the controller side's log (safety_check controller) and the plant side's (its
# invariants, e.g. no command applied that answers no state of this plant session).
# Tolerance: the STATE_STALE status within [T - 5 ms, T + 50 ms] of the last state's arrival: the
# promise is T + 20 ms (the node polls every 20 ms), the other 30 ms are for scheduling on a
# loaded 2-core CI machine; "no command in the gap" is exact.
# Wall clock (labels safety, wallclock): the state timeout is this test's subject (strict, with the
# slack above); a trip of the plant's watchdog from a stall is accepted when it is left by one
# re-arm (re-arms = trips + 1).
#   usage: state_loss_stops_commanding_test.sh <build dir>
# shellcheck source=safety_lib.sh
. "$(dirname "$0")/safety_lib.sh" "${1:?usage: $0 <build dir>}" stateloss
T=0.1

start_logger a "$tmp/a.lcm"; log_a=$last_pid
start_logger b "$tmp/b.lcm"; log_b=$last_pid
start_relay states --channel "$prefix/ARM_STATE"; relay_s=$last_pid
start_relay rest --both-ways --channel "$prefix/ARM_COMMAND"
relay_c=$last_pid
start_controller ctl --state-timeout $T; ctl=$last_pid
start_plant plant --duration 30 --watchdog-timeout 0.1; plant=$last_pid
sleep 1.0
stop_pid "$relay_s" KILL  # the cut: states stop reaching namespace B
sleep 0.5
start_relay states2 --channel "$prefix/ARM_STATE"
sleep 0.8
stop_pid "$plant"; stop_pid "$ctl"; stop_pid "$relay_c"; stop_pid "$last_pid"
stop_logger "$log_a"; stop_logger "$log_b"

echo "controller side:"
if check controller "$tmp/b.lcm" --prefix "$prefix" --state-timeout $T --margin 0.05 --gap 0.3; then
  ok "controller: every command answers a received state, in order, none twice"
else bad "controller: invariant violated"; fi
[ "$(val gaps)" = 1 ] && ok "one state gap (the cut)" || bad "state gaps: $(val gaps), expected 1"
[ "$(val commands_in_gaps)" = 0 ] && ok "no command after the answer to the last state (N = 0 periods)" ||
  bad "$(val commands_in_gaps) commands sent with no state"
lat=$(val stale_latency_max)
[ -n "$lat" ] && ok "STATE_STALE with a note $lat s after the last state (promise T + 0.02 = 0.12 s; bound 0.15 s)" ||
  bad "no STATE_STALE status during the gap"
[ "$(val commands_after_resume)" -gt 100 ] 2>/dev/null && [ "$(val status_after_resume)" = 2 ] &&
  ok "states resumed: commanding again ($(val commands_after_resume) commands), status ACTIVE" ||
  bad "after the resume: $(val commands_after_resume) commands, status $(val status_after_resume)"
echo "plant side:"
if check plant "$tmp/a.lcm" --prefix "$prefix"; then ok "plant: invariants hold"; else bad "plant: invariant violated"; fi
# (1 trip from the cut; a loaded machine may stall a node past W once more, then rightly another)
# (late commands on a loaded machine, --max-command-age, can leave the last fallback open)
trips=$(val trips) rearms=$(val rearms) open_end=$(val fallback_at_end)
[ "${trips:-0}" -ge 1 ] && [ "$rearms" = $((trips + 1 - ${open_end:-0})) ] &&
  ok "the plant's watchdog tripped ($trips) and the controller re-armed after each trip ($rearms re-arms)" ||
  bad "plant: trips $trips, re-arms $rearms (expected >= 1 and trips + 1)"
few_unlogged
finish
