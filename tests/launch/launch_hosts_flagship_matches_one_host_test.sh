#!/usr/bin/env bash
# arm-launch --hosts: the flagship (launch/scenarios/hotswap_panda.yaml, lockstep, its full 6 s:
# the swap at 2 s, the set point at 4 s, the payload at 4.5 s, the objective at 5 s) run with the
# plant and arm-logger, the controller and the planner in three host namespaces joined by a
# bridge (udpm://...?ttl=1 over veths) ends in the same state, bit for bit, as the same run with
# every process in one namespace (loopback, ttl=0). Lockstep makes the run a function of its
# inputs, not of the network's timing, so there is no tolerance: every ARM_STATE logged in both
# runs (matched by step_count) must have the same q and qd, compared as the exact bits (Python's
# float.hex of armlog csv's 17 significant digits, which read back to the logged double), and
# the final state (step 6000) must be among them (a logger can drop datagrams under load, so a pair
# whose logs lack the final state is run again, at most 3 pairs). Both runs must meet the flagship's expect:
# (arm-scenario report, exit 0), the hosts run's log must hold the controller's ARM_COMMANDs
# (they crossed the bridge from host 2 to host 1), and every namespace of both runs (hosts,
# switch, the single one) and of this test must be gone afterwards. Also: SIGINT in the middle of
# a realtime run across hosts (each process checked to run in its host's namespace first): exit
# 130, the four namespaces and every process gone.
# Wall clock (label wallclock): the compared runs are lockstep (no timing in them; a logger that
# drops datagrams under load costs a re-run, see above); the realtime run is only interrupted.
# Exit 77 (skip) without root, ip or network namespaces.
#   usage: launch_hosts_flagship_matches_one_host_test.sh <source dir> <build dir>
. "$(dirname "$0")/launch_test_lib.sh" "$@" "armhosts_t$$"
armlog="$build/tools/armlog/armlog"
[ -x "$armlog" ] || { echo "FAIL: $armlog is not built (cmake --build $build --target armlog)"; exit 1; }
flag="$src/launch/scenarios/hotswap_panda.yaml"

run() {  # run <label> <launcher args...>
  local label="$1"; shift
  local start rc
  start=$(date +%s%N)
  "$launcher" --build-dir "$build" --log "$tmp/$label.lcm" --progress 0 "$@" "$flag" \
    >"$tmp/$label.out" 2>"$tmp/$label.err"
  rc=$?
  if [ $rc -eq 0 ]; then ok "$label: launcher exit 0, expectations met ($(( ($(date +%s%N) - start) / 1000000 )) ms)"
  else bad "$label: launcher exit $rc"; cat "$tmp/$label.out" "$tmp/$label.err"; fi
  [ -z "$(ours)" ] && ok "$label: no namespace left behind" || bad "$label: namespaces left behind: $(ours | tr '\n' ' ')"
}
compare() {  # compare <one csv> <hosts csv>: exit 0 same, 1 different, 2 a log lacks the final state
python3 - "$1" "$2" <<'EOF'
import sys
def states(path):
    rows = {}
    with open(path) as f:
        header = f.readline().strip().split(",")
        for line in f:
            cols = line.strip().split(",")
            # exact bits: 17 significant digits read back to the logged double
            rows[int(cols[0])] = [float(x).hex() for x in cols[1:]]
    return header, rows
h1, one = states(sys.argv[1])
h2, hosts = states(sys.argv[2])
if h1 != h2 or not one or not hosts:
    print("FAIL: the two csv files differ in columns or are empty (%d, %d rows)" % (len(one), len(hosts)))
    sys.exit(1)
last = max(max(one), max(hosts))
common = sorted(set(one) & set(hosts))
fail = 0
diff = [s for s in common if one[s] != hosts[s]]
if diff:
    s = diff[0]
    i = next(k for k in range(len(one[s])) if one[s][k] != hosts[s][k])
    print("FAIL: %d of %d common states differ; the first at step %d, %s: one host %s, hosts %s"
          % (len(diff), len(common), s, h1[i + 1], one[s][i], hosts[s][i]))
    fail = 1
if len(common) < 0.5 * last:
    print("FAIL: only %d states in both logs of %d steps (the logger lost too many to compare)" % (len(common), last))
    fail = 1
if last != 6000:
    print("FAIL: the last state is at step %d, not 6000 (6 s at 1 ms)" % last)
    fail = 1
if not fail and (last not in one or last not in hosts):
    print("note: the final state (step %d) is missing from the %s log (the logger dropped it: see the "
          "report's lost column); the %d common states are identical"
          % (last, "one-host" if last not in one else "hosts", len(common)))
    sys.exit(2)
if not fail:
    q = hosts[last]
    print("ok: %d states in both logs (of %d steps) identical to the bit, the final one (step %d) included: "
          "q[0] = %s, qd[0] = %s" % (len(common), last, last, q[0], q[len(q) // 2]))
sys.exit(fail)
EOF
}

# A logger can still lose a datagram on a loaded machine (the kernel's socket buffer overflows;
# lcm-logger, used before arm-logger, lost a tenth of them here): a pair of runs in which either
# log lacks the final state is run again, 3 pairs at most.
for attempt in 1 2 3; do
  run one --netns-name "${base}_one"
  run hosts --hosts --netns-name "${base}_h"
  [ $failures -eq 0 ] || break
  for label in one hosts; do
    "$armlog" csv "$tmp/$label.lcm" --channel 'panda/ARM_STATE' --fields step_count,q,qd -o "$tmp/$label.csv" \
      2>"$tmp/$label.csv.err" || bad "$label: armlog csv failed: $(cat "$tmp/$label.csv.err")"
  done
  [ $failures -eq 0 ] || break
  compare "$tmp/one.csv" "$tmp/hosts.csv"
  rc=$?
  [ $rc -eq 2 ] && [ $attempt -lt 3 ] && { echo "note: running the pair again (attempt $((attempt + 1)) of 3)"; continue; }
  [ $rc -eq 0 ] && passes=$((passes + 1)) || bad "the hosts run does not end in the one-host run's state (above)"
  break
done

grep -q "3 host namespaces on a bridge" "$tmp/hosts.err" &&
  grep -q "controller on ${base}_h-h2" "$tmp/hosts.err" && grep -q "planner on ${base}_h-h3" "$tmp/hosts.err" &&
  ok "hosts: plant and logger on ${base}_h-h1, controller on -h2, planner on -h3" ||
  { bad "hosts: the placement was not announced"; cat "$tmp/hosts.err"; }
commands=$("$armlog" info "$tmp/hosts.lcm" 2>/dev/null | grep -c 'panda/ARM_COMMAND' || true)
[ "${commands:-0}" -gt 0 ] && ok "hosts: the log (host 1) holds the controller's ARM_COMMANDs (from host 2)" ||
  bad "hosts: no panda/ARM_COMMAND in the hosts run's log"

# SIGINT (Ctrl-C) mid-run across hosts (a realtime copy of the flagship, 6 s of wall time):
# exit 130, every namespace (three hosts and the switch) gone, no process of the run left.
sed 's/^clock: lockstep/clock: realtime/' "$flag" >"$tmp/realtime.yaml"
"$launcher" --build-dir "$build" --hosts --netns-name "${base}_int" --log "$tmp/int.lcm" --progress 0 \
  "$tmp/realtime.yaml" >"$tmp/int.out" 2>&1 &
launch_pid=$!
for _ in $(seq 100); do grep -q "arm-plant: robot" "$tmp/int.out" && break; sleep 0.1; done
[ "$(ours | wc -l)" -eq 4 ] && ok "SIGINT: 4 namespaces while running (3 hosts and the switch)" ||
  bad "SIGINT: $(ours | wc -l) namespaces while running, not 4: $(ours | tr '\n' ' ')"
# Each process in its host: ip netns identify names the namespace of a pid.
for node in arm-plant:h1 arm-controller:h2 arm-planner:h3 arm-logger:h1; do
  pat="${node%%:*}"; want="${base}_int-${node##*:}"
  [ "$pat" = arm-logger ] && pid=$(pgrep -f "arm-logger .*$tmp/int.lcm" | head -n 1) ||
    pid=$(pgrep -f "$pat --scenario $tmp/realtime.yaml" | head -n 1)
  got=$([ -n "$pid" ] && ip netns identify "$pid")
  [ "$got" = "$want" ] && ok "SIGINT run: $pat runs in $want" || bad "SIGINT run: $pat (pid ${pid:-none}) in '${got}', not $want"
done
sleep 1
kill -INT "$launch_pid"; wait "$launch_pid"; rc=$?
[ $rc -eq 130 ] && ok "SIGINT: launcher exit 130" || { bad "SIGINT: launcher exit $rc"; cat "$tmp/int.out"; }
[ -z "$(ours)" ] && ok "SIGINT: every namespace removed" || bad "SIGINT: namespaces left behind: $(ours | tr '\n' ' ')"
pgrep -f "$tmp/realtime.yaml" >/dev/null && bad "SIGINT: a process of the run is still there" ||
  ok "SIGINT: every process stopped"

echo "$passes passed, $failures failed"
[ $failures -eq 0 ]
