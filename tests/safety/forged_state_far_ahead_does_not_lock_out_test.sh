#!/usr/bin/env bash
# Forged states (docs/safety.md, promise 6): an unsigned arm_state_t that carries the plant's own
# session id and a seq far ahead cannot lock the controller out of its plant. Before the fix one
# such packet (seq + 10^9) made every genuine state after it "older than the newest" for good.
# Setup: plant (namespace A, fixed --sender-id so the forger knows the session; it learns the
# start's session_nonce from one genuine state, --sniff-nonce) and controller
# (namespace B) joined by plain arm-relays (states A -> B, commands both ways); a test publisher, safety_forge, sends
# the forged states in namespace B, next to the controller. Two phases, 1 s apart:
#   1  one forged state, seq 10^9: refused (REASON_OUT_OF_RANGE, a suspect jump), never answered,
#      and the controller goes on answering the genuine states;
#   2  three consecutive forged states, seq 2 x 10^9, + 1, + 2 (the second confirms the jump, so
#      it and the third are taken and answered): the controller follows the genuine states again
#      once the forged ones are silent for its --state-timeout T (a re-sync).
# Checked from the controller side's log (safety_check forged, 0.8 s after each phase's first
# forged state) and the plant side's (its invariants). Tolerances: the longest time without a
# new answer to a genuine state is bounded by 0.5 s in both phases: the promise is 0 periods in
# phase 1 and T = 0.1 s (plus one state) in phase 2; the rest is scheduling slack for a loaded
# 2-core machine (a node descheduled for tens of ms). Before the fix it was the whole window.
# The counts of answers are lower bounds (200 of the ~800 states in each window).
#   usage: forged_state_far_ahead_does_not_lock_out_test.sh <build dir>
# shellcheck source=safety_lib.sh
. "$(dirname "$0")/safety_lib.sh" "${1:?usage: $0 <build dir>}" forged
forge_bin="$safety_build/tests/safety/safety_forge"
[ -x "$forge_bin" ] || { echo "FAIL: $forge_bin is not built"; exit 1; }
T=0.1 plant_id=2001 f1=1000000000 f2=2000000000

start_logger a "$tmp/a.lcm"; log_a=$last_pid
start_logger b "$tmp/b.lcm"; log_b=$last_pid
# (states only A -> B, so the forged ones stay in B as a forger's next to the controller would;
# commands both ways, as the other fault tests do)
start_relay states --channel "$prefix/ARM_STATE"; relay=$last_pid
start_relay rest --both-ways --channel "$prefix/ARM_COMMAND"; relay_c=$last_pid
start_controller ctl --state-timeout $T; ctl=$last_pid
start_plant plant --duration 60 --sender-id $plant_id; plant=$last_pid
forge() {  # forge <seq> <count>
  in_b "$forge_bin" --lcm-url "$url" --channel "$prefix/ARM_STATE" --sender $plant_id --seq "$1" \
    --count "$2" --sniff-nonce >>"$tmp/forge.out" 2>&1 || bad "safety_forge failed: $(cat "$tmp/forge.out")"
}
sleep 1.0
forge $f1 1
sleep 1.0
forge $f2 3
sleep 1.0
stop_pid "$plant"; stop_pid "$ctl"; stop_pid "$relay"; stop_pid "$relay_c"
stop_logger "$log_a"; stop_logger "$log_b"

echo "phase 1, one forged state:"
if check forged "$tmp/b.lcm" --prefix "$prefix" --from $f1 --below $f2 --window 0.8; then
  r=$(val forged_refused) a=$(val forged_answers) g=$(val genuine_answers_after) l=$(val longest_silence_after)
  [ "$r" = 1 ] && [ "$a" = 0 ] && ok "the forged state was refused and not answered" ||
    bad "forged state: refused $r, answered $a (expected 1, 0)"
  [ "${g:-0}" -gt 200 ] && ok "$g genuine states answered after it (> 200 in 0.8 s)" ||
    bad "only ${g:-0} genuine states answered after the forged one: locked out"
  awk -v l="$l" 'BEGIN { exit !(l < 0.5) }' && ok "longest silence after it $l s (< 0.5 s; 0 periods promised)" ||
    bad "the controller stopped answering for $l s"
else bad "no forged state in the controller side's log"; fi
echo "phase 2, three forged states (a confirmed jump):"
if check forged "$tmp/b.lcm" --prefix "$prefix" --from $f2 --window 0.8; then
  r=$(val forged_refused) a=$(val forged_answers) g=$(val genuine_answers_after) l=$(val longest_silence_after)
  # (1 refused, 2 answered expected; a genuine state that slips in between two forged ones (the
  # forger descheduled between its publishes) drops the candidate, so the next forged one is
  # suspect again: 2 and 1. Three forged states make a taken jump all but certain.)
  if [ "$r" = 1 ] && [ "$a" = 2 ]; then ok "the first forged state was refused, the second (confirming it) and the third taken and answered"
  elif [ "$r" = 2 ] && [ "$a" = 1 ]; then ok "two forged states refused (a genuine state came between them), the third taken"
  else bad "forged states: refused $r, answered $a (expected 1 and 2, or 2 and 1)"; fi
  [ "${g:-0}" -gt 200 ] && ok "$g genuine states answered after them (> 200 in 0.8 s)" ||
    bad "only ${g:-0} genuine states answered after the forged ones: locked out"
  awk -v l="$l" 'BEGIN { exit !(l < 0.5) }' && ok "longest silence after them $l s (< 0.5 s; T = $T s promised)" ||
    bad "the controller stopped answering for $l s"
else bad "no forged state in the controller side's log"; fi
resyncs=$(sed -n 's/.*state seq jumps refused [0-9]* (re-syncs \([0-9]*\)).*/\1/p' "$tmp/ctl.err")
[ "${resyncs:-x}" = 1 ] && ok "the controller re-synchronised once, after the forged jump it took" ||
  bad "controller: re-syncs ${resyncs:-none} (expected 1): $(tail -n 1 "$tmp/ctl.err")"
echo "plant side:"
if check plant "$tmp/a.lcm" --prefix "$prefix"; then ok "plant: invariants hold"; else bad "plant: invariant violated"; fi
# (phase 2 holds the controller off for T = W, so the watchdog may trip once there; a loaded
# machine may stall a node past W once more, or make its commands late (--max-command-age):
# every trip must be left by one re-arm, except one still in force when the run stops)
trips=$(val trips) rearms=$(val rearms) open_end=$(val fallback_at_end)
[ "$rearms" = $((trips + 1 - ${open_end:-0})) ] && ok "$trips watchdog trip(s), $rearms re-arms (one per fallback$([ "${open_end:-0}" = 1 ] && echo "; the last still in force at the end"))" ||
  bad "plant: trips $trips, re-arms $rearms, in the fallback at the end ${open_end:-?} (expected re-arms = trips + 1 - that)"
few_unlogged
finish
