#!/usr/bin/env bash
# arm-plant's command line: bad input exits 2 with one line that says what to do; a run over
# memq:// (no network) ends after --duration with exit 0 and the summary line; SIGINT and SIGTERM
# end a run without --duration cleanly (exit 0, summary, "stopped by signal").
# Wall clock (label wallclock): the realtime run's step count is exact whatever the scheduling
# (sim time counts steps: a plant behind real time takes longer, never fewer steps); nothing is
# timed.
#   usage: arm_plant_cli_test.sh <arm-plant>
set -u
plant=${1:?usage: $0 <arm-plant>}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0

expect_error() {  # <needle> <args...>: exit 2, exactly one "error:" line containing needle
  local needle=$1; shift
  "$plant" "$@" >"$tmp/out" 2>"$tmp/err"
  local rc=$?
  local lines
  lines=$(grep -c "error:" "$tmp/err")
  if [ "$rc" -ne 2 ] || [ "$lines" -ne 1 ] || ! grep -q -- "$needle" "$tmp/err"; then
    echo "FAIL: arm-plant $* -> exit $rc, expected 2 and one error line with '$needle':"; cat "$tmp/err"; fail=1
  fi
}

expect_error "--robot is required"
expect_error "unknown robot 'r2d2'" --robot r2d2
expect_error "--initial-q has 3 entries but robot 'planar_2link' has 2 joints" --robot planar_2link --initial-q 1,2,3 --lcm-url memq://
expect_error "outside joint 'joint1'" --robot planar_2link --initial-q 4,0 --lcm-url memq://
expect_error "not in {realtime,lockstep}" --robot planar_2link --clock fast
expect_error "--rate 5000 Hz is above the step rate" --robot planar_2link --rate 5000 --lcm-url memq://
expect_error "cannot open LCM" --robot planar_2link --lcm-url bogus://x
expect_error "channel prefix" --robot planar_2link --prefix 'a b' --lcm-url memq://
printf 'plant:\n  dt: 0.001\n  bogus: 1\n' >"$tmp/bad.yaml"
expect_error "unknown key 'plant.bogus'" --robot planar_2link --scenario "$tmp/bad.yaml"
expect_error "cannot open file" --robot planar_2link --scenario "$tmp/missing.yaml"

# A short realtime run with nobody commanding: exit 0, banner and summary.
printf 'plant:\n  dt: 0.001\n  fallback: {kp: 30.0, kd: 3.0}\n' >"$tmp/ok.yaml"
"$plant" --robot planar_2link --scenario "$tmp/ok.yaml" --lcm-url memq:// --duration 0.2 2>"$tmp/err"
rc=$?
if [ "$rc" -ne 0 ] || ! grep -q "^arm-plant: 200 steps (0.200 s sim)" "$tmp/err" || grep -q "warning: plant.fallback" "$tmp/err"; then
  echo "FAIL: realtime --duration 0.2 run (exit $rc):"; cat "$tmp/err"; fail=1
fi
"$plant" --robot planar_2link --scenario "$tmp/ok.yaml" --lcm-url memq:// --clock lockstep --duration 1 2>"$tmp/err" &
pid=$!
sleep 0.3
kill -0 "$pid" 2>/dev/null || { echo "FAIL: lockstep without a controller must wait, not exit"; fail=1; }
wait_signal() {  # <signal>
  "$plant" --robot planar_2link --scenario "$tmp/ok.yaml" --lcm-url memq:// 2>"$tmp/sig.err" &
  local p=$!
  sleep 0.3
  kill "-$1" "$p"
  wait "$p"
  local r=$?
  if [ "$r" -ne 0 ] || ! grep -q "steps (.* s sim).*(stopped by signal)$" "$tmp/sig.err"; then
    echo "FAIL: SIG$1 -> exit $r:"; cat "$tmp/sig.err"; fail=1
  fi
}
kill -TERM "$pid"; wait "$pid"
rc=$?
if [ "$rc" -ne 0 ] || ! grep -q "^arm-plant: 0 steps .*re-sent" "$tmp/err"; then
  echo "FAIL: lockstep run stopped by SIGTERM (exit $rc):"; cat "$tmp/err"; fail=1
fi
wait_signal INT
wait_signal TERM

[ "$fail" -eq 0 ] && echo "PASS" || echo "FAILED"
exit "$fail"
