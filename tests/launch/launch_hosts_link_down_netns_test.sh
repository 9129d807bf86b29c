#!/usr/bin/env bash
# arm-launch --hosts 3, a host's link taken down mid-run: the controller's host (host 2) loses its
# link to the switch (the switch's port h2 set down, as a pulled cable) while a realtime run goes,
# and comes back later. Checked:
#   - the launcher says which host went away and what ran there ("host <name>-h2
#     (arm-controller) went away: ..."), and that it is back;
#   - the controller, cut off from the plant's states, reports STALE (armctl status on host 2,
#     which still reaches its own host's controller);
#   - the plant holds: it keeps stepping (its states go on into the log on host 1) on its
#     watchdog fallback, ARM_FLAG_WATCHDOG_FALLBACK set, and stays within 0.05 rad of where the
#     fallback began (the fallback is gravity compensation plus a PD hold, kp 30 and kd 3 from
#     the scenario; the arm is at rest at its set point when the link goes, so a sag of more than
#     0.05 rad means it did not hold);
#   - no process died (exit 0 or 1: the cut trips the watchdog, which the scenario's expect: may
#     count), and every namespace is gone afterwards.
# Wall clock (label wallclock): realtime. No timing is asserted: each step is waited for (the
# controller ACTIVE, then STALE) with generous limits, and what is checked comes from the log.
# Exit 77 (skip) without root, ip or network namespaces.
#   usage: launch_hosts_link_down_netns_test.sh <source dir> <build dir>
. "$(dirname "$0")/launch_test_lib.sh" "$@" "armlink_t$$"
armlog="$build/tools/armlog/armlog"
armctl_bin="$build/tools/armctl/armctl"
for b in "$armlog" "$armctl_bin"; do
  [ -x "$b" ] || { echo "FAIL: $b is not built (tools/build.sh)"; exit 1; }
done
name="${base}_r"
url="udpm://239.255.76.67:7667?ttl=1"
armctl2() { ip netns exec "${name}-h2" "$armctl_bin" --lcm-url "$url" "$@"; }

cat >"$tmp/link.yaml" <<'YAML'
# the link-down test: a realtime set-point run long enough to cut and restore a host's link
name: link_down
cites: "Koditschek (1987), Theorem 3 (eq. 20)"
robot: planar_2link
clock: realtime
duration: 12.0
initial_q: [0.3, -0.2]
plant: {motors: false, friction: false, fallback: {kp: 30.0, kd: 3.0}}
controller:
  law: pd_gravity
  gains: {kp: [20, 10], kd: [3, 0.5]}
  set_point: [0.6, -0.4]
  state_timeout: 0.3
YAML

"$launcher" --build-dir "$build" --hosts 3 --netns-name "$name" --log "$tmp/link.lcm" --progress 0 \
  --start-timeout 60 "$tmp/link.yaml" >"$tmp/launch.out" 2>"$tmp/launch.err" &
launch_pid=$!

active=0
for _ in $(seq 200); do
  kill -0 "$launch_pid" 2>/dev/null || break
  if armctl2 --timeout 0.5 status >"$tmp/status.out" 2>&1 && grep -q ", ACTIVE law pd_gravity" "$tmp/status.out"; then
    active=1; break
  fi
  sleep 0.1
done
[ $active -eq 1 ] && ok "the controller on host 2 is ACTIVE" || { bad "the controller never became ACTIVE"; cat "$tmp/status.out" "$tmp/launch.err"; }
sleep 1  # the arm settles near its set point before the cut
ip -n "${name}-sw" link set h2 down && ok "host 2's switch port is down" || bad "could not take h2 down"
stale=0
for _ in $(seq 100); do
  # exit 3 while cut (no plant state reaches host 2), but the controller's status is printed
  armctl2 --timeout 0.5 status >"$tmp/stale.out" 2>&1
  if grep -q ", STALE law" "$tmp/stale.out"; then
    stale=1; break
  fi
  sleep 0.1
done
[ $stale -eq 1 ] && ok "the controller cut off from the states reports STALE" ||
  { bad "the controller never reported STALE"; cat "$tmp/stale.out"; }
went=0
for _ in $(seq 50); do
  grep -q "host ${name}-h2 (arm-controller) went away" "$tmp/launch.err" && { went=1; break; }
  sleep 0.1
done
[ $went -eq 1 ] && ok "the launcher says host ${name}-h2 (arm-controller) went away" ||
  { bad "the launcher did not say which host went away"; cat "$tmp/launch.err"; }
sleep 1.5  # the plant holds on its fallback meanwhile
ip -n "${name}-sw" link set h2 up && ok "host 2's switch port is up again" || bad "could not bring h2 up"

wait "$launch_pid"
rc=$?
launch_pid=""
[ $rc -eq 0 ] || [ $rc -eq 1 ] && ok "launcher exit $rc (no process died)" ||
  { bad "launcher exit $rc"; cat "$tmp/launch.out" "$tmp/launch.err"; }
grep -q "host ${name}-h2 is back" "$tmp/launch.err" && ok "the launcher says host 2 is back" ||
  bad "the launcher did not say host 2 is back"
[ -z "$(ours)" ] && ok "no namespace left behind" || bad "namespaces left behind: $(ours | tr '\n' ' ')"

"$armlog" csv "$tmp/link.lcm" --channel 'planar_2link/ARM_STATE' --fields step_count,arm_flags,q \
  -o "$tmp/states.csv" 2>"$tmp/csv.err" || bad "armlog csv failed: $(cat "$tmp/csv.err")"
python3 - "$tmp/states.csv" <<'PY'
import sys
rows = []
with open(sys.argv[1]) as f:
    head = f.readline().strip().split(",")
    for line in f:
        v = line.strip().split(",")
        rows.append((int(v[0]), int(v[1]), [float(x) for x in v[2:]]))
# the longest run of consecutive states with the watchdog fallback after the controller was on
best, run, start = (0, 0), 0, 0
seen_armed = False
for i, (step, flags, q) in enumerate(rows):
    fb = flags & 1
    if not fb:
        seen_armed = True
    if fb and seen_armed:
        if run == 0:
            start = i
        run += 1
        if run > best[1]:
            best = (start, run)
    else:
        run = 0
start, n = best
if n < 100:
    print("FAIL: no stretch of fallback states after the controller took over (longest %d)" % n); sys.exit(1)
q0 = rows[start][2]
drift = max(max(abs(a - b) for a, b in zip(r[2], q0)) for r in rows[start:start + n])
steps = rows[start + n - 1][0] - rows[start][0]
print("ok: the plant stepped on through the cut: %d states (%d steps) on its fallback" % (n, steps))
if drift < 0.05:
    print("ok: the plant held: q within %.2g rad of where the fallback began (tolerance 0.05)" % drift)
    sys.exit(0)
print("FAIL: the plant did not hold: q drifted %.3g rad on its fallback" % drift); sys.exit(1)
PY
[ $? -eq 0 ] && passes=$((passes + 1)) || failures=$((failures + 1))

echo "$passes passed, $failures failed"
[ $failures -eq 0 ]
