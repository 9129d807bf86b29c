#!/usr/bin/env bash
# The certificate guard (controller/node/README.md) against a loop that a command delay makes
# unstable: the fault tests' arm (the 2-link arm, PD plus gravity, Theorem 3, realtime at 1 kHz,
# plant in namespace A, controller in B; guard_delay_2link.yaml is safety_2link.yaml with the
# robot file's friction on), with arm-relay holding every ARM_COMMAND for 200 ms. PD plus gravity
# at w ~ 9 rad/s gets a phase lag of w x 0.2 s ~ 100 degrees from that delay: the arm swings, V
# rises, the certificate is CERT_VIOLATED report after report and the torque reaches the 150 N m
# limit. Two runs of 3 s:
#   - unguarded (the precondition, what the arm does today): some joint moves more than 1 rad
#     from the set point and some |tau_applied| exceeds 100 N m;
#   - guarded (--guard pd_gravity with gains the delay leaves stable: the damping kd / M ~ 4.5
#     rad/s per joint lags 0.9 rad at 0.2 s, inside the 1.57 rad a delayed damper tolerates, and
#     the stiffness is small beside it): CONTROLLER_STATUS says GUARD_TRIPPED with a reason,
#     armctl status prints it, the commands after the trip are the guard law's, and from 1 s
#     after the trip to the end (the 200 ms of old commands still in flight at the trip, then the
#     hold's own settling) the arm stays within 1 rad of the held q on every joint, no
#     |tau_applied| exceeds 30 N m, and it has come to rest (|q'| < 0.1 rad/s over the last
#     0.5 s).
# Tolerances are wide on purpose: the runs are realtime on a loaded 2-core machine, so when the
# guard trips and where the arm is then depend on scheduling. The in-flight commands push the arm
# on after the trip (0.4 to 0.6 rad), and the hold's K1 = 3 N m/rad against joint 1's 2.4 N m of
# stiction leaves a dead band of 0.8 rad: measured 0.41 to 0.54 rad from the held q, at most
# 13 N m, at rest from about 1 s after the trip. The figures are printed.
#   usage: guard_stops_delayed_command_swing_test.sh <build dir>
# shellcheck source=safety_lib.sh
. "$(dirname "$0")/safety_lib.sh" "${1:?usage: $0 <build dir>}" guarddelay
scenario="$safety_dir/guard_delay_2link.yaml"
armctl_bin="$safety_build/tools/armctl/armctl"
[ -x "$armctl_bin" ] && [ -x "$armlog_bin" ] || { echo "FAIL: armctl or armlog is not built"; exit 1; }
duration=3.0
# K1 [N m/rad], K2 [N m s/rad] per joint: K2 ~ 4.5 M_ii (M_11 ~ 0.33, M_22 ~ 6.6e-3 kg m^2) and
# K1 ~ 2 K2 / s at most, so that the crossover stays near 5 rad/s, where 0.2 s lags 1 rad.
guard="pd_gravity:kp=3,kp=0.1,kd=1.5,kd=0.03"

run() {  # run <name> <arm-controller options...>
  local name=$1; shift
  start_logger a "$tmp/$name.a.lcm"; local la=$last_pid
  start_relay "$name" --both-ways --rule "$prefix/ARM_COMMAND:delay=0.2"; local relay=$last_pid
  start_controller "$name.ctl" "$@"; local ctl=$last_pid
  start_plant "$name.plant" --duration "$duration"; local plant=$last_pid
  # armctl status near the end, while the plant still runs (namespace B: the controller's side)
  (sleep "$(awk -v d="$duration" 'BEGIN { print d - 1.0 }')"
   in_b "$armctl_bin" --lcm-url "$url" --prefix "$prefix" --timeout 2 status >"$tmp/$name.armctl" 2>&1) &
  local status_pid=$!
  wait "$plant"; local rc=$?
  [ $rc -eq 0 ] && ok "$name: the plant ran its $duration s" || bad "$name: arm-plant exit $rc: $(tail -n 2 "$tmp/$name.plant.err")"
  wait "$status_pid"
  stop_pid "$ctl"; stop_pid "$relay"
  stop_logger "$la"
}
# csv <name> <channel suffix> <fields>: the plant side's log as CSV (no header)
csv() { "$armlog_bin" csv "$tmp/$1.a.lcm" --channel "$prefix/$2" --fields "$3" | tail -n +2; }

run unguarded
csv unguarded ARM_STATE utime,q[0],q[1],tau_applied[0],tau_applied[1] >"$tmp/unguarded.states"
read -r swing tau_u <<<"$(awk -F, '{ d0 = $2 - 0.5; d1 = $3 - 0.3; if (d0 < 0) d0 = -d0; if (d1 < 0) d1 = -d1
  if (d0 > m) m = d0; if (d1 > m) m = d1; t0 = $4 < 0 ? -$4 : $4; t1 = $5 < 0 ? -$5 : $5
  if (t0 > t) t = t0; if (t1 > t) t = t1 } END { printf "%.3f %.1f\n", m, t }' "$tmp/unguarded.states")"
awk -v m="${swing:-0}" -v t="${tau_u:-0}" 'BEGIN { exit !(m > 1.0 && t > 100.0) }' &&
  ok "unguarded: the delayed loop swings: max |q - q_set| $swing rad (> 1), max |tau| $tau_u N m (> 100)" ||
  bad "unguarded: no swing to stop (max |q - q_set| ${swing:-?} rad, max |tau| ${tau_u:-?} N m)"
grep -q "certificate guard" "$tmp/unguarded.armctl" && bad "unguarded: armctl reports a guard" ||
  ok "unguarded: armctl status shows no guard"

run guarded --guard "$guard"
csv guarded CONTROLLER_STATUS guard_state,guard_trip_utime,guard_hold_q[0],guard_hold_q[1],guard_reason \
  | awk -F, '$1 == 2' | head -n 1 >"$tmp/guarded.trip"
IFS=, read -r _ t_trip h0 h1 reason <"$tmp/guarded.trip"
if [ -n "${t_trip:-}" ] && [ -n "${reason:-}" ]; then
  ok "guarded: CONTROLLER_STATUS says GUARD_TRIPPED: $reason"
else
  bad "guarded: no CONTROLLER_STATUS with GUARD_TRIPPED and a reason"
  finish; exit
fi
grep -q "certificate guard: TRIPPED at t = .*: law pd_gravity .*; pd_gravity holds q = \[" "$tmp/guarded.armctl" &&
  ok "guarded: armctl status: $(grep -o 'certificate guard: TRIPPED.\{0,60\}' "$tmp/guarded.armctl")..." ||
  bad "guarded: armctl status does not show the trip: $(cat "$tmp/guarded.armctl")"
csv guarded ARM_STATE utime,q[0],q[1],tau_applied[0],tau_applied[1],qd[0],qd[1] >"$tmp/guarded.states"
# from 1 s after the trip to the end
read -r n dev tau_g <<<"$(awk -F, -v t0="$t_trip" -v h0="$h0" -v h1="$h1" '$1 >= t0 + 1000000 { n++
  d0 = $2 - h0; d1 = $3 - h1; if (d0 < 0) d0 = -d0; if (d1 < 0) d1 = -d1
  if (d0 > m) m = d0; if (d1 > m) m = d1; a0 = $4 < 0 ? -$4 : $4; a1 = $5 < 0 ? -$5 : $5
  if (a0 > t) t = a0; if (a1 > t) t = a1 } END { printf "%d %.4f %.2f\n", n, m, t }' "$tmp/guarded.states")"
t_rel=$(awk -F, -v t0="$t_trip" 'NR == 1 { printf "%.3f", (t0 - $1) * 1e-6 }' "$tmp/guarded.states")
echo "guarded: tripped $t_rel s into the run, holding q = ($h0, $h1) rad"
[ "${n:-0}" -gt 300 ] && ok "guarded: $n states from 1 s after the trip to the end" ||
  bad "guarded: only ${n:-0} states from 1 s after the trip (tripped $t_rel s into a $duration s run)"
awk -v d="${dev:-9}" -v t="${tau_g:-999}" 'BEGIN { exit !(d < 1.0 && t < 30.0) }' &&
  ok "guarded: held: max |q - q_hold| $dev rad (< 1), max |tau| $tau_g N m (< 30) from 1 s after the trip" ||
  bad "guarded: not held: max |q - q_hold| ${dev:-?} rad, max |tau| ${tau_g:-?} N m from 1 s after the trip"
speed=$(awk -F, '{ u[NR] = $1; a = $6 < 0 ? -$6 : $6; b = $7 < 0 ? -$7 : $7; v[NR] = a > b ? a : b }
  END { for (i = NR; i > 0 && u[i] >= u[NR] - 500000; i--) if (v[i] > m) m = v[i]; printf "%.4f", m }' "$tmp/guarded.states")
awk -v v="${speed:-9}" 'BEGIN { exit !(v < 0.1) }' && ok "guarded: at rest: max |q'| $speed rad/s (< 0.1) over the last 0.5 s" ||
  bad "guarded: still moving: max |q'| ${speed:-?} rad/s over the last 0.5 s"
csv guarded ARM_COMMAND utime,law_name >"$tmp/guarded.commands"
after=$(awk -F, -v t0="$t_trip" '$1 > t0 + 300000 && $2 != "pd_gravity" { n++ } END { print n + 0 }' "$tmp/guarded.commands")
[ "$after" = 0 ] && ok "guarded: every applied command from 0.3 s after the trip is the guard law's (no swap back)" ||
  bad "guarded: $after commands of another law after the trip"
finish
