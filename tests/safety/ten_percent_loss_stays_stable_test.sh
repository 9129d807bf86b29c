#!/usr/bin/env bash
# Promise 5 of docs/safety.md: at 10 % loss both ways the closed loop stays stable, and the
# Lyapunov reports say how much it degraded. The same run twice, 2 s of realtime at 1 kHz (the
# two-link arm, PD plus gravity, Theorem 3, from q = 0 to (0.5, 0.3)): once through a plain
# arm-relay, once with loss=0.1 on every channel both ways (reproducible random draws). Plant in namespace A,
# controller in B; the plant side's log gives the true error, the controller side's its
# LYAPUNOV reports and status.
# Stable, for both runs (safety_check loss): the K1-weighted error |e|_K1 = sqrt(e' K1 e) never
# exceeds its value when control began by more than 5 %, i.e. 1/2 e' K1 e stays below 1.1 V(0)
# (Theorem 3: it is below V(t) <= V(0) without loss, the arm starting at rest; a lost command holds
# the previous torque one more 1 ms period, a lost state skips a cycle, which at w ~ 9 rad/s moves
# V by far less than 10 %), and the final error (at 2 s; ~0.6 exp(-16) rad in theory, realtime
# sampling on a loaded machine adds jitter) is below 10 mrad. The degradation is printed:
# final-error ratio, V(end)/V(0) ratio, the largest rise of V above its running minimum, and the
# CERT_VIOLATED reports, lossy against clean. The loss itself is checked: the controller counted
# at least 5 % of the states as missed (10 % expected; the binomial 5-sigma bound on ~2000 states
# is 3.4 %, so 5 % cannot fail by chance), and the relay dropped some of every direction.
# Wall clock (labels safety, wallclock): the bounds are on the error and V, which a node that is
# scheduled late moves little (a late command holds the torque longer, as a lost one does); the
# loss counts are reproducible random and bounded as above; nothing is timed.
#   usage: ten_percent_loss_stays_stable_test.sh <build dir>
# shellcheck source=safety_lib.sh
. "$(dirname "$0")/safety_lib.sh" "${1:?usage: $0 <build dir>}" loss10

run() {  # run <name> <relay options...>
  local name=$1; shift
  start_logger a "$tmp/$name.a.lcm"; local la=$last_pid
  start_logger b "$tmp/$name.b.lcm"; local lb=$last_pid
  start_relay "$name" --both-ways "$@"; local relay=$last_pid
  start_controller "$name.ctl"; local ctl=$last_pid
  start_plant "$name.plant" --duration 2.0; local plant=$last_pid
  wait "$plant"; local rc=$?
  [ $rc -eq 0 ] && ok "$name: the plant ran its 2 s" || bad "$name: arm-plant exit $rc: $(tail -n 2 "$tmp/$name.plant.err")"
  stop_pid "$ctl"; stop_pid "$relay"
  stop_logger "$la"; stop_logger "$lb"
}
run clean
run lossy --rule "$prefix/.*:loss=0.1" --seed 10

if check loss --clean-a "$tmp/clean.a.lcm" --clean-b "$tmp/clean.b.lcm" --lossy-a "$tmp/lossy.a.lcm" \
  --lossy-b "$tmp/lossy.b.lcm" --prefix "$prefix" --set-point 0.5,0.3 --kp 30,0.6 --final-bound 0.01; then
  ok "both runs stable: |e|_K1 within 5 % of its start, final error < 10 mrad"
else bad "not stable"; fi
missed=$(sed -n 's/^lossy:.* \([0-9]*\) states missed$/\1/p' "$tmp/check.out")
states=$(sed -n 's/^lossy: states \([0-9]*\),.*/\1/p' "$tmp/check.out")
[ -n "$missed" ] && [ -n "$states" ] && [ $((missed * 20)) -ge "$states" ] &&
  ok "the controller counted $missed of ~$states states missed (loss 10 %)" ||
  bad "states missed ${missed:-?} of ${states:-?}: the loss did not happen"
d1=$(sed -n 's/^arm-relay A->B total: .*dropped \([0-9]*\).*/\1/p' "$tmp/lossy.relay")
d2=$(sed -n 's/^arm-relay B->A total: .*dropped \([0-9]*\).*/\1/p' "$tmp/lossy.relay")
[ "${d1:-0}" -gt 0 ] && [ "${d2:-0}" -gt 0 ] && ok "the relay dropped $d1 A->B and $d2 B->A" ||
  bad "relay drops: A->B ${d1:-?}, B->A ${d2:-?}"
finish
