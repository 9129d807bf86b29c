#!/usr/bin/env bash
# Promise 4 of docs/safety.md (sessions), the replay on a fixed plant id: a plant restarted with
# the same --sender-id refuses every command a dead controller sent to its previous start. The
# controller (session 1001) commands plant 5005 for 1 s and is killed, the plant is stopped, and a
# new plant is started with --sender-id 5005 again (realtime: a new session_nonce). When it has
# published more states than the log's commands answer (so each replayed command answers a state
# this plant did publish, with the seq it had), a test publisher (armlog play in namespace B)
# replays the dead controller's logged commands through the relay at the speed they were sent.
# Before the nonce the new plant applied them and the arm moved; now it applies none and refuses
# each on state_nonce (REASON_FOREIGN_SESSION).
# Setup: plant in namespace A, controller and replayer in B, one plain arm-relay both ways.
# Checked: the new plant's summary says 0 commands applied (exact) and its refusals (at least
# half of the logged commands: a burst through the relay can lose datagrams in the LCM receive
# queues of a loaded machine, so the count is a lower bound that only shows the replay reached the
# plant); the refusal lines it prints name state_nonce and no other reason.
# Wall clock (labels safety, wallclock): "none applied" is exact; the count is a lower bound.
#   usage: plant_restarted_with_same_sender_id_refuses_logged_commands_test.sh <build dir>
# shellcheck source=safety_lib.sh
. "$(dirname "$0")/safety_lib.sh" "${1:?usage: $0 <build dir>}" sameid
[ -x "$armlog_bin" ] || { echo "FAIL: $armlog_bin is not built"; exit 1; }

start_logger b "$tmp/b1.lcm"; log_b1=$last_pid
start_relay relay --both-ways; relay=$last_pid
start_controller ctl1 --sender-id 1001; ctl1=$last_pid
start_plant plant1 --duration 60 --sender-id 5005; plant1=$last_pid
sleep 1.0
stop_pid "$ctl1" KILL   # the controller dies...
stop_pid "$plant1"      # ...and the plant is stopped
stop_logger "$log_b1"   # (b1.lcm: the dead controller's commands)
start_plant plant2 --duration 60 --sender-id 5005; plant2=$last_pid   # restarted, the same id
sleep 1.6
in_b "$armlog_bin" play "$tmp/b1.lcm" --channel "$prefix/ARM_COMMAND" --lcm-url "$url" --speed 1 \
  >"$tmp/replay.out" 2>&1 || bad "armlog play failed: $(cat "$tmp/replay.out")"
sleep 0.3
stop_pid "$plant2"; stop_pid "$relay"

check controller "$tmp/b1.lcm" --prefix "$prefix" --gap 10 >/dev/null
n1=$(val commands)
echo "session 1001 sent $n1 commands to the first start of plant 5005"
[ -n "$n1" ] && [ "$n1" -ge 500 ] && ok "the log holds $n1 commands of the dead controller" ||
  bad "the log holds ${n1:-no} commands (expected >= 500: 1 s at 1 kHz)"
grep -q "start nonce" "$tmp/plant1.err" && grep -q "start nonce" "$tmp/plant2.err" &&
  ok "both starts announce their nonce" || bad "no start nonce in the banners"
nonce1=$(sed -n 's/.*start nonce \(0x[0-9a-f]*\).*/\1/p' "$tmp/plant1.err" | head -n 1)
nonce2=$(sed -n 's/.*start nonce \(0x[0-9a-f]*\).*/\1/p' "$tmp/plant2.err" | head -n 1)
[ -n "$nonce1" ] && [ "$nonce1" != "$nonce2" ] && ok "the restart has a new nonce ($nonce1, then $nonce2)" ||
  bad "nonces $nonce1 and $nonce2"
summary=$(grep "commands applied" "$tmp/plant2.err" | tail -n 1)
applied=$(echo "$summary" | sed -n 's/.*commands applied \([0-9]*\) \/ refused \([0-9]*\).*/\1/p')
refused=$(echo "$summary" | sed -n 's/.*commands applied \([0-9]*\) \/ refused \([0-9]*\).*/\2/p')
[ "$applied" = 0 ] && ok "the restarted plant applied none of the replayed commands" ||
  bad "the restarted plant applied ${applied:-?} commands: $summary"
[ -n "$n1" ] && [ "${refused:-0}" -ge $((n1 / 2)) ] &&
  ok "it refused $refused replayed commands (of $n1 logged)" ||
  bad "it refused ${refused:-0} commands, expected >= half of $n1: $summary"
lines=$(grep -c "refused arm_command_t" "$tmp/plant2.err")
nonce_lines=$(grep -c "refused arm_command_t.*REASON_FOREIGN_SESSION state_nonce:" "$tmp/plant2.err")
[ "$lines" -ge 1 ] && [ "$lines" = "$nonce_lines" ] &&
  ok "every refusal it printed ($lines) is REASON_FOREIGN_SESSION on state_nonce" ||
  bad "$nonce_lines of $lines printed refusals are on state_nonce: $(grep "refused arm_command_t" "$tmp/plant2.err" | head -n 3)"
finish
