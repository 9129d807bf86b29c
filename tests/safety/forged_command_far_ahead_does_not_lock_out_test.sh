#!/usr/bin/env bash
# Forged commands (docs/safety.md, promise 8), the command-side twin of
# forged_state_far_ahead_does_not_lock_out_test.sh: an unsigned arm_command_t that carries the
# controller's own session id and a seq far ahead cannot lock the controller out of the plant.
# Before the fix one such packet (a copy of a genuine command, seq + 10^9) was applied and made
# every genuine command after it "older" (REASON_STALE) for good: the plant's watchdog tripped
# and its fallback held the arm until the controller restarted with a new session.
# Setup: plant (namespace A) and controller (namespace B) joined by plain arm-relays (states
# A -> B, commands both ways); a test publisher, safety_forge --copy-command, sniffs one genuine
# command in namespace A, next to the plant, and re-sends it there with its seq moved up. Two
# phases, 1 s apart:
#   1  one forged command, seq + 10^9: refused (REASON_OUT_OF_RANGE, a suspect jump), never
#      applied, and the plant goes on applying the genuine commands;
#   2  three consecutive forged commands, seq + 2 x 10^9, + 1, + 2 (the second confirms the jump,
#      so it and the third are applied): the plant takes the genuine commands again once the
#      forged ones are silent for its --watchdog-timeout W (a re-sync, through the fallback the
#      silence trips and a re-arm).
# Checked from the plant side's log (safety_check forged-commands, 0.8 s after each phase's first
# forged command, and its invariants, the forged seqs left out of the in-order rule).
# Tolerances: the longest time without a newly applied genuine command is bounded by 0.5 s in
# both phases: the promise is 0 periods in phase 1 and W = 0.1 s plus one state in phase 2; the
# rest is scheduling slack for a loaded 2-core machine (a node descheduled for tens of ms). Before
# the fix it was the whole window. The counts of applied commands are lower bounds (200 of the
# ~800 in each window).
#   usage: forged_command_far_ahead_does_not_lock_out_test.sh <build dir>
# shellcheck source=safety_lib.sh
. "$(dirname "$0")/safety_lib.sh" "${1:?usage: $0 <build dir>}" forgedcmd
forge_bin="$safety_build/tests/safety/safety_forge"
[ -x "$forge_bin" ] || { echo "FAIL: $forge_bin is not built"; exit 1; }
f1=1000000000 f2=2000000000

start_logger a "$tmp/a.lcm"; log_a=$last_pid
start_logger b "$tmp/b.lcm"; log_b=$last_pid
start_relay states --channel "$prefix/ARM_STATE"; relay=$last_pid
start_relay rest --both-ways --channel "$prefix/ARM_COMMAND"; relay_c=$last_pid
start_controller ctl; ctl=$last_pid
start_plant plant --duration 60 --watchdog-timeout 0.1; plant=$last_pid
forge() {  # forge <seq offset> <count>
  in_a "$forge_bin" --lcm-url "$url" --channel "$prefix/ARM_COMMAND" --copy-command \
    --seq-offset "$1" --count "$2" >>"$tmp/forge.out" 2>&1 || bad "safety_forge failed: $(cat "$tmp/forge.out")"
}
sleep 1.0
forge $f1 1
sleep 1.0
forge $f2 3
sleep 1.0
stop_pid "$plant"; stop_pid "$ctl"; stop_pid "$relay"; stop_pid "$relay_c"
stop_logger "$log_a"; stop_logger "$log_b"

echo "phase 1, one forged command:"
if check forged-commands "$tmp/a.lcm" --prefix "$prefix" --from $f1 --below $f2 --window 0.8; then
  r=$(val forged_refused) a=$(val forged_applied) g=$(val genuine_applied_after) l=$(val longest_silence_after)
  [ "$r" = 1 ] && [ "$a" = 0 ] && ok "the forged command was refused and not applied" ||
    bad "forged command: refused $r, applied $a (expected 1, 0)"
  [ "${g:-0}" -gt 200 ] && ok "$g genuine commands applied after it (> 200 in 0.8 s)" ||
    bad "only ${g:-0} genuine commands applied after the forged one: locked out"
  awk -v l="$l" 'BEGIN { exit !(l < 0.5) }' && ok "longest silence after it $l s (< 0.5 s; 0 periods promised)" ||
    bad "the plant applied no new genuine command for $l s"
else bad "no forged command in the plant side's log"; fi
echo "phase 2, three forged commands (a confirmed jump):"
if check forged-commands "$tmp/a.lcm" --prefix "$prefix" --from $f2 --window 0.8; then
  r=$(val forged_refused) a=$(val forged_applied) g=$(val genuine_applied_after) l=$(val longest_silence_after)
  # (1 refused, 2 applied expected; a genuine command that slips in between two forged ones
  # drops the candidate, so the next forged one is suspect again: 2 and 1. A state may show only
  # the newer of two forged commands applied within one step: applied counts 1 or 2.)
  if [ "$r" = 1 ] && { [ "$a" = 2 ] || [ "$a" = 1 ]; }; then ok "the first forged command was refused, the second (confirming it) and the third taken ($a applied in a state)"
  elif [ "$r" = 2 ] && [ "$a" = 1 ]; then ok "two forged commands refused (a genuine one came between them), the third taken"
  else bad "forged commands: refused $r, applied $a (expected 1 and 1 or 2, or 2 and 1)"; fi
  [ "${g:-0}" -gt 200 ] && ok "$g genuine commands applied after them (> 200 in 0.8 s)" ||
    bad "only ${g:-0} genuine commands applied after the forged ones: locked out"
  awk -v l="$l" 'BEGIN { exit !(l < 0.5) }' && ok "longest silence after them $l s (< 0.5 s; W = 0.1 s promised)" ||
    bad "the plant applied no new genuine command for $l s"
else bad "no forged command in the plant side's log"; fi
resyncs=$(sed -n 's/.*command seq jumps refused [0-9]* (re-syncs \([0-9]*\)).*/\1/p' "$tmp/plant.err")
[ "${resyncs:-x}" = 1 ] && ok "the plant re-synchronised once, after the forged jump it took" ||
  bad "plant: re-syncs ${resyncs:-none} (expected 1): $(tail -n 2 "$tmp/plant.err")"
echo "plant side:"
if check plant "$tmp/a.lcm" --prefix "$prefix" --forged-from $f1; then ok "plant: invariants hold"; else bad "plant: invariant violated"; fi
# (phase 2 holds the genuine commands off for W, so the watchdog trips there once; a loaded
# machine may stall a node past W once more: every trip must be left by one re-arm, except one
# still in force when the run stops)
trips=$(val trips) rearms=$(val rearms) open_end=$(val fallback_at_end)
[ "$rearms" = $((trips + 1 - ${open_end:-0})) ] && ok "$trips watchdog trip(s), $rearms re-arms (one per fallback$([ "${open_end:-0}" = 1 ] && echo "; the last still in force at the end"))" ||
  bad "plant: trips $trips, re-arms $rearms, in the fallback at the end ${open_end:-?} (expected re-arms = trips + 1 - that)"
[ "${trips:-0}" -ge 1 ] && ok "the confirmed forged jump tripped the watchdog ($trips trip(s))" ||
  bad "no watchdog trip in phase 2: the genuine commands were not held off (trips ${trips:-none})"
few_unlogged
finish
