#!/usr/bin/env bash
# The launcher end to end: every shipped scenario (launch/scenarios/*.yaml) runs as separate
# processes (arm-plant, arm-controller, arm-logger) over udpm:// in a network namespace the
# launcher creates; the launcher must exit 0 and remove its namespace, and this test then checks
# the scenario's expect: section itself from the log (arm-scenario report). Also: the flagship
# over memq:// (one process), a run stopped by SIGINT (exit 130, namespace and processes gone),
# and a run whose controller is killed (the launcher names it with its status and exits 3); and
# --relay: the pendulum with its controller behind a lossy arm-relay in a second namespace (exit 0,
# the relay's counts printed with drops, both namespaces removed, the log is the plant side's).
# Wall clock (label wallclock): the scenarios and the relay run in lockstep, so their outcome is a
# function of their inputs, not of scheduling; the realtime copy of the flagship is only
# interrupted (SIGINT after 2 s, a SIGKILLed controller), and nothing in it is timed.
# Exit 77 (skip) when network namespaces are unavailable (not root, no ip). Every namespace of this test is deleted on exit.
#   usage: launch_scenarios_netns_test.sh <source dir> <build dir>
. "$(dirname "$0")/launch_test_lib.sh" "$@" "armlaunch_t$$"
report="$build/launch/sim/arm-scenario"

n=0
for scenario in "$src"/launch/scenarios/*.yaml; do
  name=$(basename "$scenario" .yaml); n=$((n + 1)); ns="${base}_$n"
  start=$(date +%s%N)
  "$launcher" --build-dir "$build" --netns-name "$ns" --log "$tmp/$name.lcm" --progress 0 "$scenario" \
    >"$tmp/$name.out" 2>"$tmp/$name.err"
  rc=$?
  secs=$(( ($(date +%s%N) - start) / 1000000 ))
  if [ $rc -eq 0 ]; then ok "$name: launcher exit 0 (${secs} ms)"; else
    bad "$name: launcher exit $rc"; cat "$tmp/$name.out" "$tmp/$name.err"; fi
  ns_gone "$ns" && ok "$name: namespace $ns removed" || bad "$name: namespace $ns left behind"
  # The outcome, from the log, by this test (not the launcher's word for it).
  if "$report" report "$scenario" "$tmp/$name.lcm" >"$tmp/$name.report"; then
    ok "$name: $(tail -n 1 "$tmp/$name.report")"
  else
    bad "$name: expectations not met in the log"; cat "$tmp/$name.report"
  fi
  grep -q "lost" "$tmp/$name.report" || bad "$name: the report has no per-channel table"
done
[ $n -ge 5 ] && ok "$n shipped scenarios" || bad "only $n shipped scenarios"

# The flagship with both nodes in one process.
flag="$src/launch/scenarios/hotswap_panda.yaml"
if "$launcher" --build-dir "$build" --memq --log "$tmp/memq.lcm" "$flag" >"$tmp/memq.out" 2>&1 &&
   "$report" report "$flag" "$tmp/memq.lcm" >/dev/null; then ok "flagship over memq://: expectations met"; else
  bad "flagship over memq://"; cat "$tmp/memq.out"; fi

# A realtime copy of the flagship for the interruption tests (it runs 6 s of wall time).
sed 's/^clock: lockstep/clock: realtime/' "$flag" >"$tmp/realtime.yaml"

# SIGINT (Ctrl-C) mid-run: exit 130, namespace removed, no process of the run left.
ns="${base}_int"
"$launcher" --build-dir "$build" --netns-name "$ns" --log "$tmp/int.lcm" "$tmp/realtime.yaml" \
  >"$tmp/int.out" 2>&1 &
launch_pid=$!
# Mid-run: once the plant runs (a fixed sleep from the start sent it, on a busy machine, before
# the launcher had installed its handler: the run went on to its end), then 1 s into it.
for _ in $(seq 200); do pgrep -f "arm-plant .*--scenario $tmp/realtime.yaml" >/dev/null && break; sleep 0.05; done
sleep 1
kill -INT "$launch_pid"; wait "$launch_pid"; rc=$?; launch_pid=""
[ $rc -eq 130 ] && ok "SIGINT: launcher exit 130" || { bad "SIGINT: launcher exit $rc"; cat "$tmp/int.out"; }
ns_gone "$ns" && ok "SIGINT: namespace removed" || bad "SIGINT: namespace $ns left behind"
if pgrep -f "$tmp/realtime.yaml" >/dev/null || pgrep -f "$tmp/int.lcm" >/dev/null; then
  bad "SIGINT: a process of the run is still there"; else ok "SIGINT: every process stopped"; fi
grep -q "arm-plant: .* steps" "$tmp/int.out" && ok "SIGINT: the plant printed its summary" ||
  bad "SIGINT: no plant summary"

# A controller that dies: the launcher says which, with its status, stops the rest, exits 3.
ns="${base}_die"
"$launcher" --build-dir "$build" --netns-name "$ns" --log "$tmp/die.lcm" "$tmp/realtime.yaml" \
  >"$tmp/die.out" 2>&1 &
launch_pid=$!
for _ in $(seq 50); do pid=$(pgrep -f "arm-controller --scenario $tmp/realtime.yaml" | head -n 1); [ -n "$pid" ] && break; sleep 0.1; done
sleep 1
[ -n "$pid" ] && kill -KILL "$pid"
wait "$launch_pid"; rc=$?; launch_pid=""
[ $rc -eq 3 ] && ok "dead controller: launcher exit 3" || bad "dead controller: launcher exit $rc"
grep -q "arm-controller died (killed by SIGKILL)" "$tmp/die.out" && ok "dead controller: named with its status" ||
  { bad "dead controller: not reported"; cat "$tmp/die.out"; }
ns_gone "$ns" && ok "dead controller: namespace removed" || bad "dead controller: namespace $ns left behind"
pgrep -f "$tmp/realtime.yaml" >/dev/null && bad "dead controller: the plant is still running" ||
  ok "dead controller: the rest stopped"

# --relay: controller and planner in a second namespace behind arm-relay with 2 % loss on the
# states (lockstep: a lost state is re-sent after 50 ms, so 1 s of the pendulum stays cheap).
ns="${base}_relay"
pend="$src/launch/scenarios/pd_setpoint_pendulum.yaml"
"$launcher" --build-dir "$build" --netns-name "$ns" --log "$tmp/relay.lcm" --progress 0 --duration 1 \
  --ignore-expect --relay 'pendulum_1dof/ARM_STATE:loss=0.02' --relay-seed 3 "$pend" >"$tmp/relay.out" 2>&1
rc=$?
[ $rc -eq 0 ] && ok "--relay: launcher exit 0" || { bad "--relay: launcher exit $rc"; cat "$tmp/relay.out"; }
grep -q "controller and planner in ${ns}-ctl, arm-relay between them" "$tmp/relay.out" &&
  ok "--relay: controller and planner in ${ns}-ctl" || bad "--relay: no second namespace announced"
drops=$(sed -n 's/^arm-launch: relay .*A->B pendulum_1dof\/ARM_STATE: .*dropped \([0-9]*\).*/\1/p' "$tmp/relay.out")
[ "${drops:-0}" -gt 0 ] && grep -q "^arm-launch: relay .*B->A pendulum_1dof/ARM_COMMAND: received" "$tmp/relay.out" &&
  ok "--relay: the relay's counts are printed ($drops states dropped)" ||
  { bad "--relay: no relay counts with drops"; cat "$tmp/relay.out"; }
ns_gone "$ns" && ns_gone "${ns}-ctl" && ok "--relay: both namespaces removed" || bad "--relay: a namespace was left behind"
grep -q "re-sent" "$tmp/relay.out" && ok "--relay: the plant re-sent the lost states: $(grep -o '[0-9]* states ([0-9]* re-sent)' "$tmp/relay.out")" ||
  bad "--relay: no re-sends reported"

# --auth-key: plant, controller and planner with one key; the signed loop runs, the plant refuses
# nothing, and its summary counts 0 unauthenticated commands; a group-readable key is refused.
key="$tmp/auth.key"
printf '%064x\n' 12345 >"$key"
chmod 600 "$key"
"$launcher" --build-dir "$build" --log "$tmp/auth.lcm" --progress 0 --duration 1 \
  --ignore-expect --auth-key "$key" "$pend" >"$tmp/auth.out" 2>&1
rc=$?
[ $rc -eq 0 ] && ok "--auth-key: launcher exit 0" || { bad "--auth-key: launcher exit $rc"; cat "$tmp/auth.out"; }
grep -q "commands must be signed" "$tmp/auth.out" && grep -q "unauthenticated commands 0" "$tmp/auth.out" &&
  grep -q "commands applied [1-9][0-9]* / refused 0" "$tmp/auth.out" &&
  ok "--auth-key: signed commands applied, none refused" ||
  { bad "--auth-key: the plant did not run authenticated"; cat "$tmp/auth.out"; }
chmod 644 "$key"
"$launcher" --build-dir "$build" --log "$tmp/auth2.lcm" --progress 0 --duration 1 \
  --ignore-expect --auth-key "$key" "$pend" >"$tmp/auth2.out" 2>&1
rc=$?
[ $rc -ne 0 ] && grep -q "readable by group or others" "$tmp/auth2.out" &&
  ok "--auth-key: a group-readable key is refused (exit $rc)" ||
  { bad "--auth-key: a group-readable key was accepted (exit $rc)"; cat "$tmp/auth2.out"; }

echo "$passes passed, $failures failed"
[ $failures -eq 0 ]
