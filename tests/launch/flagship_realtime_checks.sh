# shellcheck shell=bash
# Sourced by flagship_realtime_memq_test.sh and flagship_realtime_netns_test.sh: the checks of a
# realtime run of the flagship (launch/scenarios/hotswap_panda.yaml) from the launcher's exit
# status, its output, and the log (arm-scenario report, run again here: the outcome from the log,
# not the launcher's word for it). Uses the caller's ok and bad.
# Strict: the swap at t = 2 s and the set point at t = 4 s of scenario time, the final error and
# the peak torque. The run is on the wall clock, whose scheduling is not its subject: the copy of
# the flagship it runs (flagship_realtime_copy) accepts one recoverable watchdog trip a second
# (expect.recoverable_watchdog_trips, each left by a re-arm, and the refusals of late and
# pre-fallback commands the stall brings not counted) and leaves out the Lyapunov checks, which
# compare V with the law's prediction and hold only while every command is applied at the state it
# answers; they are launch_scenarios_netns_test's, in lockstep.
#   flagship_realtime_copy <src> <dest yaml>
flagship_realtime_copy() {
  sed -e 's/^expect:$/expect:\n  recoverable_watchdog_trips: 6/' -e '/^  certified:/d' \
    -e '/^  certificate:/d' -e '/^  lyapunov_non_increasing:/d' \
    "$1/launch/scenarios/hotswap_panda.yaml" >"$2"
}
#   check_flagship_realtime <launcher exit> <stdout file> <stderr file> <build> <src> <log> <yaml>
check_flagship_realtime() {
  local rc=$1 out=$2 err=$3 build=$4 src=$5 log=$6
  local flag=$7
  if [ "$rc" -eq 0 ] && grep -Eq "^scenario hotswap_panda: all [0-9]+ expectations met" "$out"; then
    ok "launcher exit 0, every expectation met"
  else
    bad "launcher exit $rc"; sed 's/^/  /' "$out" "$err"
  fi
  grep -q "realtime clock" "$err" && ok "the run was realtime" || bad "the run was not realtime"
  # The swap check brackets t = 2 s (old law last seen before it, the new one within 50 ms after).
  grep -q "expect PASS: swaps \[computed_torque at 2 s\]" "$out" &&
    ok "swap to computed_torque at t = 2 s" || bad "no swap at t = 2 s in the report"
  # The controller's own words: the set point at 4 s of sim time (a wall-clock utime in seconds
  # has 10 digits; the event firing at the first state printed t = 1.79e9 s).
  if grep -Eq "events\[1\]: new set point at t = 4(\.[0-9]+)? s" "$err"; then
    ok "the controller took the set point at t = 4 s"
  else
    bad "the controller did not take the set point at t = 4 s:"
    grep "new set point" "$err" | sed 's/^/  /'
  fi
  if "$build/launch/sim/arm-scenario" report "$flag" "$log" >"$out.report" 2>&1; then
    ok "from the log: $(tail -n 1 "$out.report")"
  else
    bad "from the log: expectations not met"; sed 's/^/  /' "$out.report"
  fi
}
