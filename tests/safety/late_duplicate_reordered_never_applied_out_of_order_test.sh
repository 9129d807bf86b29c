#!/usr/bin/env bash
# Promise 3 of docs/safety.md: late, duplicated and reordered messages are never applied out of
# order, and they are counted. Fault: one arm-relay both ways between the plant (namespace A) and
# the controller (namespace B) with, on every channel, delay 2 ms + jitter 3 ms (jitter alone
# reorders), 10 % duplication and 10 % held back 4 ms for reordering, reproducibly random.
# Checked from the logs written next to each node (each logger sees the datagrams in the order its
# node does; the order checks are exact, the counts within 5 %, see below):
#   plant side: the applied command seq (arm_state_t.last_command_seq) never decreases; every
#     command arriving with a seq at or below one already arrived is either refused REASON_STALE
#     (counted on REFUSAL and in num_commands_refused) or, when it is an exact copy of the newest,
#     ignored as a re-send (counted in the plant's summary): late + copies = refused + ignored;
#   controller side: the answered state seq never decreases and a state is answered twice only by
#     an exact re-send; every state older than the newest is refused REASON_STALE (counted):
#     late states = the controller's stale-state refusals.
# And the loop keeps control: no watchdog trip (the delays stay far below the 0.1 s watchdog).
# Wall clock (labels safety, wallclock): the order checks are exact; the counts allow for receive
# queues that overflow on a busy machine (5 %), and a watchdog trip from a stall is accepted when
# it is left by one re-arm (see the trips check).
#   usage: late_duplicate_reordered_never_applied_out_of_order_test.sh <build dir>
# shellcheck source=safety_lib.sh
. "$(dirname "$0")/safety_lib.sh" "${1:?usage: $0 <build dir>}" order

start_logger a "$tmp/a.lcm"; log_a=$last_pid
start_logger b "$tmp/b.lcm"; log_b=$last_pid
start_relay relay --both-ways --seed 7 \
  --rule "$prefix/.*:delay=0.002,jitter=0.003,duplicate=0.1,reorder=0.1,hold=0.004"
relay=$last_pid
start_controller ctl; ctl=$last_pid
start_plant plant --duration 30; plant=$last_pid
sleep 2.0
# The relay first, so every command the plant side's logger sees reaches the running plant too
# (the plant's counts are printed when it stops); 50 ms later, before its watchdog trips, the plant.
stop_pid "$relay"; sleep 0.05; stop_pid "$plant"; stop_pid "$ctl"
stop_logger "$log_a"; stop_logger "$log_b"

echo "plant side:"
if check plant "$tmp/a.lcm" --prefix "$prefix"; then ok "plant: applied commands in order, all this session's"
else bad "plant: invariant violated"; fi
late=$(val late_arrivals) copies=$(val copy_arrivals) stale=$(val refused_reason_7)
refused_total=$(val refused_total)
ignored=$(sed -n 's/.*re-sends ignored \([0-9]*\).*/\1/p' "$tmp/plant.err" | tail -n 1)
echo "  plant summary: $(grep 'steps (' "$tmp/plant.err" | tail -n 1)"
[ "${late:-0}" -gt 10 ] && [ "${copies:-0}" -gt 10 ] &&
  ok "the relay made $late late/reordered and $copies duplicate command arrivals" ||
  bad "too few faults to test: late $late, copies $copies"
# Counted: the plant's count against the logger's, within 5 %: exact on an idle machine (measured),
# but under load a node's or the logger's LCM receive queue can overflow and drop a datagram
# before it is judged or logged, so the two receivers do not see quite the same set.
# With the age rule (--max-command-age) a command can also be refused as late (REASON_STALE on
# state_seq) when a loaded machine delays it; it is then not recorded as accepted, so a reordered
# copy of it that arrives later is judged by its age too, not by its seq. So: every late or
# duplicate arrival is refused REASON_STALE (by seq or age) or ignored (all of them >= 95 % of the
# arrivals the logger saw), and the seq rule's refusals alone are not more than those arrivals
# (+ 5 %). Without late commands the two bounds are the old "equal within 5 %".
aged=$(val refused_late)
judged=$(( ${stale:-0} + ${ignored:-0} )) by_seq=$(( ${stale:-0} - ${aged:-0} + ${ignored:-0} ))
seen=$((late + copies))
[ -n "$ignored" ] && [ $((judged * 20)) -ge $((seen * 19)) ] && [ $((by_seq * 20)) -le $((seen * 21)) ] &&
  ok "every one counted: $late + $copies arrivals seen, $stale refused REASON_STALE ($aged of them as late) + $ignored ignored re-sends (within 5 %)" ||
  bad "late $late + copies $copies vs refused stale ${stale:-0} (${aged:-0} as late) + ignored ${ignored:-?}"
# A watchdog trip from a stall (checked below: left by a re-arm) brings the re-arm rule's refusals
# of the commands computed before it (REASON_NOT_ALLOWED); no other refusal is allowed.
rearm_refused=0
[ "$(val trips)" -gt 0 ] 2>/dev/null && rearm_refused=$(val refused_reason_10)
[ "${refused_total:-x}" = "$(( ${stale:-0} + ${rearm_refused:-0} ))" ] &&
  ok "no other refusal ($refused_total in all, ${rearm_refused:-0} of them by the re-arm rule after a trip)" ||
  bad "refusals: $(grep refused "$tmp/check.out" | tr '\n' ' ')"
trips=$(val trips) rearms=$(val rearms)
[ "$rearms" -ge 1 ] && [ "$rearms" -ge "$trips" ] && [ "$rearms" -le $((trips + 1)) ] &&
  ok "in control from the first re-arm on ($trips watchdog trips: 0 expected, the delays are far below W; a loaded machine may stall a node past it)" ||
  bad "trips $trips, re-arms $rearms"
echo "controller side:"
if check controller "$tmp/b.lcm" --prefix "$prefix" --gap 1.0; then
  ok "controller: states answered in order, each once (or by an exact re-send)"
else bad "controller: invariant violated"; fi
ls=$(val late_states) sr=$(val stale_state_refusals)
[ "${ls:-0}" -gt 10 ] && [ $((sr * 20)) -ge $((ls * 19)) ] && [ $((sr * 20)) -le $((ls * 21)) ] &&
  ok "$ls late states seen, $sr refused REASON_STALE and counted by the controller (within 5 %, as above)" ||
  bad "late states $ls, stale refusals $sr"
echo "  relay: $(grep 'total' "$tmp/relay.relay" | tr '\n' ' ')"
few_unlogged
finish
