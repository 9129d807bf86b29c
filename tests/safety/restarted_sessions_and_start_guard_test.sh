#!/usr/bin/env bash
# Promise 4 of docs/safety.md (sessions): a controller restarted with a new session is recognised
# (it takes control only after the plant's fallback and a re-arm), commands of the previous
# session are refused (a test publisher, armlog play in namespace B, replays them through the
# relay after the restart: every one refused, none applied), a restarted plant is recognised by
# the controller (it re-arms on the new plant session), and commands computed for the previous
# plant session that arrive while the new plant starts are refused (the start guard: REASON_NOT_ALLOWED
# before its first state, REASON_FOREIGN_SESSION after), none applied.
# Setup: plant in namespace A, controllers in B, one plain arm-relay both ways; controller
# sessions 1001 and 1002 (fixed ids, so the log can be read by session).
# Checked from the plant side's log (safety_check plant): the invariants (each applied command is
# in the log, for this plant session, in order; no fallback exit without a re-arm; no hand-over
# between sessions without a fallback), and the counts below. "None applied" is exact; the counts
# of refused replays are lower bounds that only show the replays reached the plant: at least half
# of the first (replayed at twice the rate; a burst through the relay loses datagrams in the
# LCM receive queues of a loaded machine: 82 % arrived at 4x in one run) and at least 100
# (0.1 s at 1 kHz) of the second reach the new plant, whose start time under load is not known.
# Wall clock (labels safety, wallclock): "none applied" is exact; the counts are lower bounds (see
# above), and a stall past W adds a trip that must be left by one re-arm (re-arms = trips + 2).
#   usage: restarted_sessions_and_start_guard_test.sh <build dir>
# shellcheck source=safety_lib.sh
. "$(dirname "$0")/safety_lib.sh" "${1:?usage: $0 <build dir>}" session
[ -x "$armlog_bin" ] || { echo "FAIL: $armlog_bin is not built"; exit 1; }

start_logger a "$tmp/a.lcm"; log_a=$last_pid
start_logger b "$tmp/b1.lcm"; log_b1=$last_pid
start_relay relay --both-ways; relay=$last_pid
start_controller ctl1 --sender-id 1001; ctl1=$last_pid
start_plant plant1 --duration 60; plant1=$last_pid
sleep 1.0
stop_pid "$ctl1" KILL                # the controller dies...
stop_logger "$log_b1"                # (b1.lcm: the commands of session 1001 only)
start_logger b "$tmp/b2.lcm"; log_b2=$last_pid
start_controller ctl2 --sender-id 1002; ctl2=$last_pid   # ...and is restarted: a new session
sleep 0.6
# A test publisher replays session 1001's commands into namespace B; the relay carries them to A.
in_b "$armlog_bin" play "$tmp/b1.lcm" --channel "$prefix/ARM_COMMAND" --lcm-url "$url" --speed 2 \
  >"$tmp/replay1.out" 2>&1 || bad "armlog play failed: $(cat "$tmp/replay1.out")"
sleep 0.3
# The plant restarts (a new plant session) while the old plant session's commands are replayed.
in_b "$armlog_bin" play "$tmp/b1.lcm" --channel "$prefix/ARM_COMMAND" --lcm-url "$url" --speed 1 \
  >"$tmp/replay2.out" 2>&1 &
replay2=$!; safety_pids+=("$replay2")
sleep 0.1
stop_pid "$plant1"
start_plant plant2 --duration 60; plant2=$last_pid
wait "$replay2" || bad "armlog play (2) failed: $(cat "$tmp/replay2.out")"
sleep 0.5
stop_pid "$plant2"; stop_pid "$ctl2"; stop_pid "$relay"
stop_logger "$log_a"; stop_logger "$log_b2"

check controller "$tmp/b1.lcm" --prefix "$prefix" --gap 10 >/dev/null
n1=$(val commands)
echo "session 1001 sent $n1 commands (replayed twice)"
if check plant "$tmp/a.lcm" --prefix "$prefix"; then
  ok "plant: invariants hold (applied commands in the log, this plant session's, in order; re-arms; no hand-over without a fallback)"
else bad "plant: invariant violated"; fi
[ "$(val plant_sessions)" = 2 ] && ok "two plant sessions" || bad "plant sessions: $(val plant_sessions)"
w1=$(val applied_sender_1001) w2=$(val applied_sender_1002)
[ -n "$w1" ] && [ -n "$w2" ] && [ "${w2%,*}" -gt "${w1#*,}" ] &&
  ok "session 1002 controls from state ${w2%,*}, after the last state applying 1001 (${w1#*,}); never 1001 again" ||
  bad "applied windows: 1001 $w1, 1002 $w2"
# (1001 at start, 1002 after the kill's fallback, 1002 on the new plant: 3 with the one trip; a
# stall of the loaded machine past W adds a trip and its re-arm)
# (late commands on a loaded machine can leave the last fallback open at the end)
trips=$(val trips) rearms=$(val rearms) open_end=$(val fallback_at_end)
[ "${trips:-0}" -ge 1 ] && [ "$rearms" = $((trips + 2 - ${open_end:-0})) ] &&
  ok "$rearms re-arms: 1001 at start, 1002 after the fallback ($trips trips), 1002 on the new plant" ||
  bad "re-arms $rearms, trips $trips (expected trips + 2)"
# (REASON_STALE also counts commands refused as late by the age rule, --max-command-age, when a
# loaded machine delays them: session 1002's are taken out; session 1001's late ones stay in (a
# replay of a command that was refused as late is refused as late again, not by its seq), so
# the upper bound allows its own commands once more)
s7=$(val refused_plant1_reason_7) l2=$(val refused_plant1_late_sender_1002)
r1=$(( ${s7:-0} - ${l2:-0} ))
# (the first replay, and the start of the second while the old plant still runs)
[ -n "$n1" ] && [ "${r1:-0}" -ge $((n1 / 2)) ] && [ "${r1:-0}" -le $((3 * n1)) ] &&
  ok "replayed session 1001: $r1 commands (replay of $n1 and part of the second) refused REASON_STALE by the old plant, none applied" ||
  bad "replayed session 1001: ${r1:-0} refused REASON_STALE of $n1"
g8=$(val refused_plant2_reason_8) g10=$(val refused_plant2_reason_10)
g=$(( ${g8:-0} + ${g10:-0} ))
[ "$g" -ge 100 ] &&
  ok "new plant: $g replayed commands of the old plant session refused (${g8:-0} REASON_FOREIGN_SESSION, ${g10:-0} REASON_NOT_ALLOWED before its first state)" ||
  bad "new plant refused ${g8:-0} + ${g10:-0} old-session commands (expected >= 100: 0.1 s of the replay)"
grep -q "session " "$tmp/plant2.err" && check controller "$tmp/b2.lcm" --prefix "$prefix" --gap 10 --sender 1002 >/dev/null &&
  ok "controller 1002: answered both plant sessions in order" || bad "controller 1002: invariant violated"
few_unlogged
finish
