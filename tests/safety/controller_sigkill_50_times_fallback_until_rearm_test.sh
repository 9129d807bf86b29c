#!/usr/bin/env bash
# Promise 2 of docs/safety.md for a stopped controller: the controller is SIGKILLed 50 times at
# random (reproducible random draws) times during motion and restarted at once each time; the plant's watchdog must
# engage the fallback after every kill within [W - 5 ms, W + 50 ms] of the dead session's last
# command (W = 0.1 s plus one 1 ms step is the promise; the rest is slack for scheduling on a loaded
# 2-core machine), and the plant must never leave the fallback without a re-arm: checked on every
# state from the plant side's lcm log (safety_check plant: each fallback exit is an armed command,
# in the log, of this plant session, answering a state at or after the first state of that
# fallback episode; no session takes over from another without a fallback in between).
# Motion: each session drives the arm to the other of two set points 0.9 rad apart (PD plus
# gravity, w ~ 9 rad/s), and is killed 0.2 to 0.5 s after its start (reproducible random bash RANDOM), so the
# arm is moving at the kill; the test requires that at least 45 of the 50 killed sessions got
# control and moved the arm (> 0.2 rad/s): a session that starts slowly on a loaded machine may
# be killed before it controls, which is no failure of the plant (it is still checked).
# Setup: plant in namespace A, controllers in namespace B, one plain arm-relay both ways.
# Wall clock (labels safety, wallclock): the watchdog's time after each kill is this test's subject
# (strict, with the slack above); extra trips from stalls are accepted when each is left by one
# re-arm (re-arms = trips + 1), and slow session starts by the 45-of-50 floor.
#   usage: controller_sigkill_50_times_fallback_until_rearm_test.sh <build dir> [kills] [seed]
# shellcheck source=safety_lib.sh
. "$(dirname "$0")/safety_lib.sh" "${1:?usage: $0 <build dir> [kills] [seed]}" sigkill
kills=${2:-50}
RANDOM=${3:-2026}
W=0.1

start_logger a "$tmp/a.lcm"; log_a=$last_pid
start_relay relay --both-ways; relay=$last_pid
start_plant plant --duration 600 --watchdog-timeout $W; plant=$last_pid
times=""
for i in $(seq "$kills"); do
  if [ $((i % 2)) -eq 1 ]; then sp=-0.4,-0.2; else sp=0.5,0.3; fi
  start_controller "ctl$i" --no-wait --set-point "$sp"
  pid=$last_pid
  t=$(printf '0.%03d' $((200 + RANDOM % 300)))  # 0.200 .. 0.499 s
  times="$times $t"
  sleep "$t"
  kill -KILL "$pid"
  wait "$pid" 2>/dev/null
done
start_controller last --set-point 0.0,0.0; ctl=$last_pid
sleep 0.6
stop_pid "$plant"; stop_pid "$ctl"; stop_pid "$relay"
stop_logger "$log_a"
echo "kill times after each start [s]:$times"

check plant "$tmp/a.lcm" --prefix "$prefix" --watchdog $W --margin 0.05
sessions=$(val controller_sessions) trips=$(val trips) rearms=$(val rearms) inctl=$(val sessions_in_control)
handovers=$(val violations_handover); handovers=${handovers:-0}
other=$(( $(val violations) - handovers ))
[ "$other" -eq 0 ] &&
  ok "plant: never out of the fallback without a re-arm (every exit checked), applied in order; every trip within [$W - 0.005, $W + 0.05] s" ||
  bad "plant: $other violations of the fallback, re-arm, order or watchdog-time rules"
[ "$handovers" -eq 0 ] && ok "every kill ended in the fallback: no session took over without it" ||
  bad "$handovers of $kills kills: the restarted session took over without a fallback and without a re-arm (no fallback state logged and the plant's trip counter did not rise)"
# A controller killed before its first command (a slow start on a loaded machine) leaves no
# session in the log and nothing to trip: it is no failure of the plant (seen once in CI: 50 of
# 51 sessions). So: at least 90 % of the sessions seen, and one trip per killed session that
# held control (all but the last, which is not killed).
[ "$sessions" -le $((kills + 1)) ] && [ "$sessions" -ge $((kills * 9 / 10 + 1)) ] &&
  ok "$sessions controller sessions seen (of $((kills + 1)) started)" ||
  bad "controller sessions: $sessions, expected $((kills * 9 / 10 + 1)) to $((kills + 1))"
# each killed session in control ends in a trip or (the gap) an unguarded hand-over; a stall of
# the loaded machine may add a trip; every fallback episode (the start's and one per trip) is left
# by exactly one re-arm
[ $((trips + handovers)) -ge $((inctl - 1)) ] && [ "$rearms" -eq $((trips + 1)) ] &&
  ok "$trips watchdog trips (+ $handovers unguarded hand-overs) for $((inctl - 1)) killed sessions in control ($kills kills); $rearms re-arms, one per fallback episode" ||
  bad "watchdog trips $trips, hand-overs $handovers, killed sessions in control $((inctl - 1)), re-arms $rearms (expected trips + 1)"
[ "$inctl" -ge $((kills * 9 / 10 + 1)) ] && [ "$(val sessions_moving)" -ge $((kills * 9 / 10)) ] &&
  ok "$inctl sessions got control, $(val sessions_moving) moved the arm (kills during motion)" ||
  bad "only $inctl sessions in control, $(val sessions_moving) moving"
echo "watchdog latency [s]: min $(val watchdog_latency_min) max $(val watchdog_latency_max)"
echo "fallback episodes whose every state the logger dropped (seen by the trip counter): $(val fallback_episodes_unlogged)"
few_unlogged
finish
