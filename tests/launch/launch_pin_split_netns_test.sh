#!/usr/bin/env bash
# arm-launch --pin split: the pendulum scenario at wall-clock speed (--clock realtime, 2 s) as
# separate processes in a network namespace, with the plant pinned to the launcher's first CPU
# and the controller to its second. Checked from the kernel, not from the launcher's word: while
# the run goes, the Cpus_allowed_list of the running arm-plant and arm-controller processes
# (/proc/PID/status) must be exactly those CPUs; the run must still meet the scenario's
# expect: (exit 0) and remove its namespace. And the refusals: --pin split with --memq, and with
# only one CPU allowed (taskset -c), exit 2 with the reason.
# Wall clock (label wallclock): realtime, about CPU pinning. Strict: the allowed CPUs and the
# pendulum's outcome (final error and speed, no refusal, no swap). Its Lyapunov checks (V
# non-increasing, certified, the certificate's violation count) are left out: they compare V along the measured motion with the
# law's prediction, which in realtime holds only while every command is applied at the state it
# answers, and a command late by a few steps without a trip failed them on a busy machine; they
# are launch_scenarios_netns_test's, in lockstep. Pinned, each node shares its one CPU with
# whatever else runs there, so a busy machine may leave one unscheduled for the plant's watchdog
# timeout: up to one such trip a second of the 2 s run is accepted, each left by a re-arm
# (recoverable_watchdog_trips: 2 in the copy of the scenario; the re-arm rule's refusals and the
# plant's refusals of late commands, which the same stalls cause, are then not counted). Scheduling is not its subject.
# Exit 77 (skip) without root, ip, network namespaces or two CPUs.
#   usage: launch_pin_split_netns_test.sh <source dir> <build dir>
. "$(dirname "$0")/launch_test_lib.sh" "$@" "armpin_$$"
command -v taskset >/dev/null 2>&1 || skip "taskset (util-linux) is not installed"
mapfile -t cpus < <(python3 -c 'import os; print("\n".join(map(str, sorted(os.sched_getaffinity(0)))))')
[ "${#cpus[@]}" -ge 2 ] || skip "fewer than two CPUs"
pend="$src/launch/scenarios/pd_setpoint_pendulum.yaml"
# The pendulum with recoverable watchdog trips accepted and without its Lyapunov checks (see the
# header).
sed -e 's/^expect:$/expect:\n  recoverable_watchdog_trips: 2/' -e '/^  certified:/d' -e '/^  certificate:/d' \
  -e '/^  lyapunov_non_increasing:/d' "$pend" >"$tmp/pendulum.yaml"
grep -q "^  recoverable_watchdog_trips: 2" "$tmp/pendulum.yaml" || bad "the scenario copy has no recoverable_watchdog_trips"
pend_rt="$tmp/pendulum.yaml"

"$launcher" --build-dir "$build" --netns-name "${base}_ns" --log "$tmp/pin.lcm" --progress 0 \
  --pin split --clock realtime --duration 2 "$pend_rt" >"$tmp/pin.out" 2>"$tmp/pin.err" &
launch_pid=$!
# cpus_of <program>: the Cpus_allowed_list of the running process whose command is <program>
# inside this run's build (empty while there is none).
cpus_of() {
  local pid
  for pid in $(pgrep -f "^$build/.*/$1 .*--scenario $pend_rt" || true); do
    sed -n 's/^Cpus_allowed_list:[[:space:]]*//p' "/proc/$pid/status" 2>/dev/null
  done | sort -u | paste -sd' '
}
plant_cpus="" controller_cpus=""
for _ in $(seq 1 200); do  # up to 10 s, every 50 ms
  [ -z "$plant_cpus" ] && plant_cpus=$(cpus_of arm-plant)
  [ -z "$controller_cpus" ] && controller_cpus=$(cpus_of arm-controller)
  [ -n "$plant_cpus" ] && [ -n "$controller_cpus" ] && break
  kill -0 "$launch_pid" 2>/dev/null || break
  sleep 0.05
done
[ "$plant_cpus" = "${cpus[0]}" ] && ok "arm-plant runs on CPU ${cpus[0]} only" ||
  bad "arm-plant's allowed CPUs: '${plant_cpus}' (expected ${cpus[0]})"
[ "$controller_cpus" = "${cpus[1]}" ] && ok "arm-controller runs on CPU ${cpus[1]} only" ||
  bad "arm-controller's allowed CPUs: '${controller_cpus}' (expected ${cpus[1]})"
wait "$launch_pid"; rc=$?; launch_pid=""
[ $rc -eq 0 ] && ok "launcher exit 0: the scenario's expectations are met pinned" ||
  { bad "launcher exit $rc"; tail -n 30 "$tmp/pin.out" "$tmp/pin.err"; }
grep -q "^arm-launch: pinning: arm-plant on CPU ${cpus[0]}, arm-controller on CPU ${cpus[1]}" "$tmp/pin.err" &&
  ok "the launcher says where it pinned them" || bad "no pinning line in the launcher's output"
ns_gone "${base}_ns" && ok "namespace ${base}_ns removed" || bad "namespace ${base}_ns left behind"

"$launcher" --build-dir "$build" --memq --pin split "$pend" >"$tmp/memq.out" 2>&1; rc=$?
[ $rc -eq 2 ] && grep -q "with --memq they are one process" "$tmp/memq.out" &&
  ok "--pin split --memq is refused (exit 2) with the reason" || { bad "--pin split --memq: exit $rc"; cat "$tmp/memq.out"; }
taskset -c "${cpus[0]}" "$launcher" --build-dir "$build" --pin split "$pend" >"$tmp/one.out" 2>&1; rc=$?
[ $rc -eq 2 ] && grep -q "needs two CPUs, but this launcher may use only CPU ${cpus[0]}" "$tmp/one.out" &&
  ok "--pin split on one CPU is refused (exit 2) with the reason" || { bad "--pin split on one CPU: exit $rc"; cat "$tmp/one.out"; }
[ -z "$(ours)" ] && ok "no namespace of this test is left" || bad "namespaces left: $(ours)"
echo "launch --pin split: $passes passed, $failures failed"
[ "$failures" -eq 0 ]
