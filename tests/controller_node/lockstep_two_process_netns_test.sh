#!/usr/bin/env bash
# arm-plant and arm-controller as two separate processes on a real bus: udpm:// multicast inside a
# private network namespace (only `lo`, URL with ttl=0, so nothing leaves the namespace), in
# lockstep, twice, each time with a swap requested over the bus by a third process: armctl sends
# `select computed_torque --at 1.0` to the running controller before the plant starts (answered
# SCHEDULED), the plant runs 2 s of sim time and must exit 0 by itself, armctl reports the swap
# ACCEPTED when the plant reaches 1.0 s, and SIGTERM ends the controller (exit 0). arm-logger
# records <prefix>/ARM_STATE and ARM_COMMAND. The runs use fixed sender ids, so the plant's
# summary lines (but their re-send counts) and every ARM_STATE both logs hold (by seq) must be
# identical, and each log must hold at least 1000 ARM_STATE events (2001 are published). Then the same scenario runs in ONE
# process over memq:// (arm-sim, the swap as a scenario event at 1.0 s): every state and every
# command the bus run logged must equal the in-process run's byte for byte, the swap included.
# Wall clock (label wallclock): lockstep, so the runs are bit-identical whatever the scheduling;
# only the plant's re-sends of a state answered late depend on it (they are not compared), and
# the 1000-state floor allows for a logger that drops datagrams on a busy machine.
# Exit 77 (ctest SKIP_RETURN_CODE) only when network namespaces are unavailable (not root, no
# `ip`, or `ip netns add` refused) or python3 is missing. The namespace and the
# temporary files are always removed.
#   usage: lockstep_two_process_netns_test.sh <arm-plant> <arm-controller> <armctl> <arm-sim> <arm-logger>
set -u
plant=${1:?usage: $0 <arm-plant> <arm-controller>}
controller=${2:?usage: $0 <arm-plant> <arm-controller> <armctl> <arm-sim>}
armctl=${3:?usage: $0 <arm-plant> <arm-controller> <armctl> <arm-sim>}
armsim=${4:?usage: $0 <arm-plant> <arm-controller> <armctl> <arm-sim> <arm-logger>}
logger=${5:?usage: $0 <arm-plant> <arm-controller> <armctl> <arm-sim> <arm-logger>}

skip() { echo "SKIP: $* (this test needs root, 'ip netns' and python3; controller_node_memq_test covers the pair in-process)"; exit 77; }
# shellcheck source=../support/multicast_netns.sh
. "$(dirname "$0")/../support/multicast_netns.sh"
require_netns_tools
command -v python3 >/dev/null 2>&1 || skip "python3 is not installed"

ns="armlock2_test_$$_${RANDOM}"
plant_pid="" ctrl_pid="" log_pid="" ctl_pid=""
tmp=$(mktemp -d)
stop_pid() {  # stop_pid <pid>: TERM, then KILL if it is still there
  [ -n "$1" ] || return 0
  if kill -0 "$1" 2>/dev/null; then
    kill -TERM "$1" 2>/dev/null
    sleep 0.2
    kill -KILL "$1" 2>/dev/null
  fi
  wait "$1" 2>/dev/null
}
cleanup() {
  stop_pid "$plant_pid"; stop_pid "$ctrl_pid"; stop_pid "$log_pid"; stop_pid "$ctl_pid"
  ip netns del "$ns" 2>/dev/null
  rm -rf "$tmp"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

make_multicast_netns "$ns" "$tmp"
url="$lcm_netns_url"
prefix="lock2"
# The plant starts at q = 0; a set-point away from it makes the arm move, so equal final states
# say the runs computed the same trajectory, not only that an arm at rest stayed at rest. No
# motor layer and no friction: the rigid 2-link arm steps fast.
set_point="0.6,-0.4"
cat >"$tmp/scenario.yaml" <<YAML
robot: planar_2link
prefix: $prefix
clock: lockstep
duration: 2.0
plant: {motors: false, friction: false}
controller:
  law: pd_gravity
  gains: {kp: 30, kd: 5}
  set_point: [0.6, -0.4]
YAML
# The in-process twin: the swap the bus run gets from armctl is a scenario event here.
cat "$tmp/scenario.yaml" >"$tmp/memq.yaml"
cat >>"$tmp/memq.yaml" <<'YAML'
events:
  - at: 1.0
    select: {law: computed_torque, gains: {kp: 100, kd: 20}}
YAML

# Prints "<count> <hex of the last payload>" for one channel of an LCM log (big-endian event
# header: sync word 0xEDA1DA01, int64 event number, int64 timestamp, int32 channel length, int32
# data length, then the channel and the data).
cat >"$tmp/last_event.py" <<'EOF'
import struct, sys
path, channel = sys.argv[1], sys.argv[2].encode()
count, last = 0, None
with open(path, "rb") as f:
    buf = f.read()
pos, header = 0, struct.Struct(">IqqII")
while pos + header.size <= len(buf):
    sync, _num, _ts, clen, dlen = header.unpack_from(buf, pos)
    if sync != 0xEDA1DA01:
        sys.exit("bad sync word 0x%08x at byte %d" % (sync, pos))
    pos += header.size
    if pos + clen + dlen > len(buf):
        break  # a truncated last event (logger stopped mid-write): ignore it
    chan, data = buf[pos:pos + clen], buf[pos + clen:pos + clen + dlen]
    pos += clen + dlen
    if chan == channel:
        count, last = count + 1, data
        seqs = globals().setdefault("seqs", {})
        seqs[struct.unpack_from(">q", data, 8 + 8 * 2)[0]] = data.hex()
# q of the last state (arm_state_t: fingerprint, utime, sender_id, seq, session_nonce, sim_utime,
# step_count, last_command_seq, last_command_sender_id, applied_mode, arm_flags, 3 counters,
# num_joints, joint_names, then q), so the caller can check that the arm moved.
q = []
if last is not None and channel.endswith(b"ARM_STATE"):
    off = 8 + 8 * 8 + 4 * 2 + 8 * 3
    (n,) = struct.unpack_from(">i", last, off)
    off += 4
    for _ in range(n):
        (slen,) = struct.unpack_from(">i", last, off)
        off += 4 + slen
    q = struct.unpack_from(">%dd" % n, last, off)
print(count, last.hex() if last is not None else "none", ",".join("%.6f" % v for v in q) or "none")
if len(sys.argv) > 3:  # every state by its seq, for comparing runs whose loggers missed some
    with open(sys.argv[3], "w") as out:
        for seq, payload in sorted(globals().get("seqs", {}).items()):
            out.write("%d %s\n" % (seq, payload))
EOF
cat >"$tmp/compare_states.py" <<'EOF'
import sys
a = dict(l.split() for l in open(sys.argv[1]))
b = dict(l.split() for l in open(sys.argv[2]))
common = sorted(set(a) & set(b), key=int)
diff = [s for s in common if a[s] != b[s]]
print("%d common states, %d differ, highest common seq %s" % (len(common), len(diff), common[-1] if common else "none"))
sys.exit(0 if len(common) >= 1000 and not diff else 1)
EOF

passes=0 failures=0
ok() { passes=$((passes + 1)); }
bad() { failures=$((failures + 1)); echo "FAIL: $*"; }

run_pair() {  # run_pair <n>: logger, controller, plant; leaves run<n>.{log,plant.err,ctrl.err,last}
  local n=$1 rc
  ip netns exec "$ns" "$logger" -f --lcm-url "$url" --channel "$prefix/ARM_(STATE|COMMAND)" "$tmp/run$n.log" \
    2>"$tmp/run$n.logger.err" &
  log_pid=$!
  ip netns exec "$ns" "$controller" --scenario "$tmp/scenario.yaml" --lcm-url "$url" --sender-id 22 \
    2>"$tmp/run$n.ctrl.err" &
  ctrl_pid=$!
  sleep 0.5  # both subscribed before the first state (a late controller only costs a re-send)
  kill -0 "$log_pid" 2>/dev/null || bad "run $n: arm-logger did not start: $(cat "$tmp/run$n.logger.err")"
  kill -0 "$ctrl_pid" 2>/dev/null || bad "run $n: arm-controller did not start: $(cat "$tmp/run$n.ctrl.err")"
  # The swap request, over the bus from its own process, queued before the plant's first state.
  ip netns exec "$ns" "$armctl" --lcm-url "$url" --prefix "$prefix" --timeout 30 \
    select computed_torque --gain kp=100 --gain kd=20 --at 1.0 --sim-clock \
    >"$tmp/run$n.ctl.out" 2>"$tmp/run$n.ctl.err" &
  ctl_pid=$!
  local w=0
  while ! grep -q "scheduled" "$tmp/run$n.ctl.out" 2>/dev/null && kill -0 "$ctl_pid" 2>/dev/null && [ $w -lt 100 ]; do
    sleep 0.05; w=$((w + 1)); done
  if grep -q "scheduled for t = 1" "$tmp/run$n.ctl.out"; then ok; else
    bad "run $n: armctl's request was not answered SCHEDULED: $(cat "$tmp/run$n.ctl.out" "$tmp/run$n.ctl.err")"; fi
  ip netns exec "$ns" "$plant" --scenario "$tmp/scenario.yaml" --lcm-url "$url" --sender-id 11 \
    2>"$tmp/run$n.plant.err" &
  plant_pid=$!
  local waited=0
  while kill -0 "$plant_pid" 2>/dev/null && [ $waited -lt 600 ]; do sleep 0.1; waited=$((waited + 1)); done
  if kill -0 "$plant_pid" 2>/dev/null; then
    bad "run $n: arm-plant still running 60 s after start (2 s of sim time)"; stop_pid "$plant_pid"
  else
    wait "$plant_pid"; rc=$?
    if [ $rc -eq 0 ]; then ok; else bad "run $n: arm-plant exited $rc"; cat "$tmp/run$n.plant.err"; fi
  fi
  plant_pid=""
  wait "$ctl_pid"; rc=$?; ctl_pid=""
  if [ $rc -eq 0 ] && grep -q "accepted" "$tmp/run$n.ctl.out"; then ok; echo "run $n armctl: $(tail -n 1 "$tmp/run$n.ctl.out")"; else
    bad "run $n: armctl exited $rc without the swap accepted: $(cat "$tmp/run$n.ctl.out" "$tmp/run$n.ctl.err")"; fi
  sleep 0.3  # the plant's last datagrams reach the logger
  kill -TERM "$ctrl_pid" 2>/dev/null; wait "$ctrl_pid"; rc=$?; ctrl_pid=""
  if [ $rc -eq 0 ]; then ok; else bad "run $n: arm-controller exited $rc after SIGTERM"; cat "$tmp/run$n.ctrl.err"; fi
  kill -INT "$log_pid" 2>/dev/null; wait "$log_pid"; log_pid=""

  local summary sent
  summary=$(grep "steps (.* s sim)" "$tmp/run$n.plant.err" | tail -n 1)
  if [[ "$summary" == "arm-plant: 2000 steps (2.000 s sim)"* ]]; then ok; echo "run $n plant: $summary"; else
    bad "run $n: no 2000-step summary from arm-plant: '$summary'"; cat "$tmp/run$n.plant.err"; fi
  # The re-send counts are the wall clock's (a state the controller answers later than the
  # plant's --resend-interval is re-sent, and its answer's copy ignored): compared without them.
  sed -E 's/ \([0-9]+ re-sent\)//; s/ \/ re-sends ignored [0-9]+//' <<<"$summary" >"$tmp/run$n.summary"
  summary=$(grep "cycles, commands sent" "$tmp/run$n.ctrl.err" | tail -n 1)
  sent=$(sed -n 's/.* commands sent \([0-9]*\) .*/\1/p' <<<"$summary")
  if [ -n "$sent" ] && [ "$sent" -ge 1000 ] && [[ "$summary" == *"law faults 0"* ]]; then ok; echo "run $n controller: $summary"; else
    bad "run $n: the controller did not answer >= 1000 states without law faults: '$summary'"; cat "$tmp/run$n.ctrl.err"; fi
  python3 "$tmp/last_event.py" "$tmp/run$n.log" "$prefix/ARM_COMMAND" "$tmp/run$n.commands" >/dev/null 2>&1
  if python3 "$tmp/last_event.py" "$tmp/run$n.log" "$prefix/ARM_STATE" "$tmp/run$n.states" >"$tmp/run$n.last" 2>"$tmp/run$n.py.err"; then
    local count; count=$(cut -d' ' -f1 "$tmp/run$n.last")
    if [ "$count" -ge 1000 ]; then ok; echo "run $n log: $count ARM_STATE events"; else
      bad "run $n: only $count ARM_STATE events logged (expected >= 1000)"; cat "$tmp/run$n.logger.err"; fi
    local q; q=$(cut -d' ' -f3 "$tmp/run$n.last")
    # pd_gravity from q = 0 towards 0.6,-0.4 rad: after 2 s joint 1 is well past 0.3 rad.
    if python3 -c "import sys; q=[float(v) for v in sys.argv[1].split(',')]; sys.exit(0 if abs(q[0]) > 0.3 else 1)" "$q" 2>/dev/null; then
      ok; echo "run $n final q: $q (set-point $set_point)"; else bad "run $n: the arm did not move towards $set_point: final q '$q'"; fi
  else
    bad "run $n: cannot parse the LCM log: $(cat "$tmp/run$n.py.err")"; echo "0 none" >"$tmp/run$n.last"
  fi
}

echo "== lockstep plant + controller over $url in namespace $ns"
run_pair 1
echo "== the same pair again"
run_pair 2

if cmp -s "$tmp/run1.summary" "$tmp/run2.summary"; then ok; else
  bad "the plant summaries differ: '$(cat "$tmp/run1.summary")' vs '$(cat "$tmp/run2.summary")'"; fi
# UDP multicast may drop a datagram on its way to the logger (not to the nodes: a lost command
# would show as a re-send in the summaries compared above), so the runs are compared on every
# state both loggers caught: same seq, same bytes, and at least 1000 of them.
if verdict=$(python3 "$tmp/compare_states.py" "$tmp/run1.states" "$tmp/run2.states"); then
  ok; echo "ARM_STATE by seq: $verdict"; else bad "ARM_STATE by seq: $verdict"; fi

echo "== the same scenario in one process over memq:// (arm-sim)"
if "$armsim" "$tmp/memq.yaml" --log "$tmp/memq.log" --plant-sender-id 11 --controller-sender-id 22 \
    --quiet >"$tmp/memq.out" 2>"$tmp/memq.err"; then ok; else bad "arm-sim failed: $(cat "$tmp/memq.err")"; fi
python3 "$tmp/last_event.py" "$tmp/memq.log" "$prefix/ARM_STATE" "$tmp/memq.states" >"$tmp/memq.last"
python3 "$tmp/last_event.py" "$tmp/memq.log" "$prefix/ARM_COMMAND" "$tmp/memq.commands" >/dev/null
# The in-process log is complete (memq drops nothing): the bus run's states and commands must
# each have an identical twin there, and the swap is inside the compared span.
if verdict=$(python3 "$tmp/compare_states.py" "$tmp/run1.states" "$tmp/memq.states"); then
  ok; echo "ARM_STATE bus vs memq: $verdict"; else bad "ARM_STATE bus vs memq: $verdict"; fi
if verdict=$(python3 "$tmp/compare_states.py" "$tmp/run1.commands" "$tmp/memq.commands"); then
  ok; echo "ARM_COMMAND bus vs memq: $verdict"; else bad "ARM_COMMAND bus vs memq: $verdict"; fi
# Commands name their law: computed_torque from the state at 1.0 s (seq 1000) on, in both runs.
if python3 - "$tmp/run1.commands" "$tmp/memq.commands" <<'PY'
import sys
for path in sys.argv[1:]:
    rows = [l.split() for l in open(path)]
    ct = sorted(int(seq) for seq, hexdata in rows if b"computed_torque" in bytes.fromhex(hexdata))
    pd = sorted(int(seq) for seq, hexdata in rows if b"pd_gravity" in bytes.fromhex(hexdata))
    assert ct and pd and max(pd) < 1000 <= min(ct), (path, max(pd) if pd else None, min(ct) if ct else None)
PY
then ok; echo "the swap is at state 1000 (t = 1.0 s) in both runs"; else bad "the swap is not at state 1000 in both runs"; fi

echo "$passes passed, $failures failed"
[ $failures -eq 0 ]
