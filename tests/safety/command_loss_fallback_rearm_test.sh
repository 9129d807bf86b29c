#!/usr/bin/env bash
# Promise 2 of docs/safety.md (command loss): when commands stop reaching the plant its watchdog
# engages the fallback within --watchdog-timeout W of the last accepted command, and commanded
# control resumes only after a re-arm: an armed command answering a state that shows the fallback.
# Fault: plant (namespace A) and controller (namespace B) joined by two arm-relays, one carrying
# only ARM_STATE (A -> B), one only ARM_COMMAND (B -> A); the command relay is SIGSTOPped for 0.4 s
# (states keep flowing, the controller keeps answering them) and SIGCONTinued, so the commands
# queued in its socket arrive late, all computed from states before the fallback: the plant must
# refuse them (REASON_STALE on state_seq when older than --max-command-age, else REASON_NOT_ALLOWED,
# the re-arm rule) and re-arm only on fresh ones.
# Checked from the plant side's log with safety_check plant: the watchdog trip within
# [W - 5 ms, W + 50 ms] of the last command's arrival (W + one 1 ms step is the promise, the rest
# is scheduling slack for a loaded 2-core machine), no fallback exit without a re-arm, late
# commands refused and counted; and from the controller side: no state gap (it was command loss).
# Wall clock (labels safety, wallclock): the watchdog's time is this test's subject, so its bound
# is strict (with the slack above); a further trip from a stall on a busy machine is accepted when
# it is left by one re-arm (re-arms = trips + 1).
#   usage: command_loss_fallback_rearm_test.sh <build dir>
# shellcheck source=safety_lib.sh
. "$(dirname "$0")/safety_lib.sh" "${1:?usage: $0 <build dir>}" cmdloss
W=0.1

start_logger a "$tmp/a.lcm"; log_a=$last_pid
start_logger b "$tmp/b.lcm"; log_b=$last_pid
start_relay states --channel "$prefix/ARM_STATE"; relay_s=$last_pid
# (only the commands: the burst of the backlog is then commands alone, which the logger next to the
# plant keeps up with; status and reports stay in namespace B)
start_relay rest --both-ways --channel "$prefix/ARM_COMMAND"
relay_c=$last_pid
start_controller ctl --state-timeout 0.1; ctl=$last_pid
start_plant plant --duration 30 --watchdog-timeout $W; plant=$last_pid
sleep 1.0
kill -STOP "$relay_c"  # the cut: commands stop reaching namespace A (they queue in the relay)
sleep 0.4
kill -CONT "$relay_c"
sleep 0.8
stop_pid "$plant"; stop_pid "$ctl"; stop_pid "$relay_c"; stop_pid "$relay_s"
stop_logger "$log_a"; stop_logger "$log_b"

echo "plant side:"
if check plant "$tmp/a.lcm" --prefix "$prefix" --watchdog $W --margin 0.05; then
  ok "plant: invariants hold (no fallback exit without a re-arm, applied in order, this session's)"
else bad "plant: invariant violated"; fi
# (a loaded machine can stall a process past W outside the cut too: the plant then rightly trips
# again; what must hold is that the cut tripped it and every trip was left by exactly one re-arm)
trips=$(val trips) rearms=$(val rearms)
[ "${trips:-0}" -ge 1 ] && ok "$trips watchdog trip(s) (1 expected from the cut; more only if the machine stalled a node past W)" ||
  bad "no watchdog trip"
lat=$(val watchdog_latency_max)
[ -n "$lat" ] && ok "fallback $lat s after the last command (promise W = $W s + 1 ms; bound $W + 0.05 s)" ||
  bad "no watchdog latency measured"
# (late commands on a loaded machine, --max-command-age, can leave the last fallback open)
open_end=$(val fallback_at_end)
[ "$rearms" = $((trips + 1 - ${open_end:-0})) ] && ok "$rearms re-arms: at start and after each trip$([ "${open_end:-0}" = 1 ] && echo " but the last, still in force at the end")" ||
  bad "re-arms: $rearms, expected $((trips + 1 - ${open_end:-0}))"
rearm_rule=$(val refused_reason_10) aged=$(val refused_late)
late=$(( ${rearm_rule:-0} + ${aged:-0} ))
[ "$late" -gt 0 ] && ok "$late late commands (computed before the fallback) refused: ${aged:-0} as older than the age limit (REASON_STALE), ${rearm_rule:-0} by the re-arm rule (REASON_NOT_ALLOWED)" ||
  bad "no late command refused: $(grep refused "$tmp/check.out" | tr '\n' ' ')"
echo "controller side:"
check controller "$tmp/b.lcm" --prefix "$prefix" --state-timeout 0.1 --gap 0.3 >/dev/null ||
  bad "controller: invariant violated"
[ "$(val gaps)" = 0 ] && ok "states never stopped: it was command loss only" || bad "state gaps: $(val gaps)"
few_unlogged
finish
