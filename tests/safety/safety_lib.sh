# shellcheck shell=bash
# Sourced by the fault tests of tests/safety: two network namespaces whose loopbacks carry LCM
# multicast (tests/support/multicast_netns.sh), the plant in namespace A, the controller in B,
# arm-relay between them (each bus opened in its namespace with --netns-a/--netns-b, so no veth and
# no traffic on the host's interfaces), arm-logger next to each side, and cleanup: every process
# this file started is stopped and both namespaces are deleted on exit, also on failure or Ctrl-C.
#   usage (in a test):  . "$(dirname "$0")/safety_lib.sh" "$build_dir" "$test_name"
# Defines: ns_a ns_b url tmp prefix scenario, start_plant / start_controller / start_relay /
# start_logger (each sets $last_pid), stop_pid, in_a, in_b, ok, bad, finish, check (safety_check).
set -u
safety_build=${1:?usage: . safety_lib.sh <build dir> <test name>}
safety_name=${2:?usage: . safety_lib.sh <build dir> <test name>}
safety_dir=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)

skip() { echo "SKIP: $* (the fault tests need root and 'ip netns')"; exit 77; }
[ "$(id -u)" -eq 0 ] || skip "not running as root"
command -v ip >/dev/null 2>&1 || skip "'ip' (iproute2) is not installed"

plant_bin="$safety_build/plant/node/arm-plant"
controller_bin="$safety_build/controller/node/arm-controller"
relay_bin="$safety_build/tools/arm_relay/arm-relay"
logger_bin="$safety_build/tools/arm_logger/arm-logger"
export armlog_bin="$safety_build/tools/armlog/armlog"  # (used by the session test)
check_bin="$safety_build/tests/safety/safety_check"
for b in "$plant_bin" "$controller_bin" "$relay_bin" "$logger_bin" "$check_bin"; do
  [ -x "$b" ] || { echo "FAIL: $b is not built"; exit 1; }
done

scenario="$safety_dir/safety_2link.yaml"
prefix=planar_2link
ns_a="armsafe_${safety_name}_$$_a"
ns_b="armsafe_${safety_name}_$$_b"
tmp=$(mktemp -d)
safety_pids=()
last_pid=""
safety_t0=$(date +%s%N)

stop_pid() {  # stop_pid <pid> [signal]: signal (TERM), wait up to 3 s, then KILL
  local pid=$1 sig=${2:-TERM}
  [ -n "$pid" ] || return 0
  if kill -0 "$pid" 2>/dev/null; then
    kill "-$sig" "$pid" 2>/dev/null
    for _ in $(seq 60); do kill -0 "$pid" 2>/dev/null || break; sleep 0.05; done
    kill -KILL "$pid" 2>/dev/null
  fi
  wait "$pid" 2>/dev/null
}
safety_cleanup() {
  local pid
  for pid in "${safety_pids[@]}"; do
    kill -0 "$pid" 2>/dev/null && kill -TERM "$pid" 2>/dev/null
  done
  sleep 0.1
  for pid in "${safety_pids[@]}"; do stop_pid "$pid"; done
  ip netns del "$ns_a" 2>/dev/null
  ip netns del "$ns_b" 2>/dev/null
  # SAFETY_KEEP=<dir>: keep the logs and outputs of a failed run there
  if [ "${failures:-0}" -gt 0 ] && [ -n "${SAFETY_KEEP:-}" ]; then
    mkdir -p "$SAFETY_KEEP" && cp -r "$tmp" "$SAFETY_KEEP/$safety_name.$$" && echo "kept in $SAFETY_KEEP/$safety_name.$$"
  fi
  rm -rf "$tmp"
}
trap safety_cleanup EXIT
trap 'exit 130' INT TERM

# shellcheck source=../support/multicast_netns.sh
. "$safety_dir/../support/multicast_netns.sh"
make_multicast_netns "$ns_a" "$tmp"
make_multicast_netns "$ns_b" "$tmp"
url="$lcm_netns_url"

passes=0 failures=0
ok() { passes=$((passes + 1)); echo "ok: $*"; }
bad() { failures=$((failures + 1)); echo "FAIL: $*"; }
in_a() { ip netns exec "$ns_a" "$@"; }
in_b() { ip netns exec "$ns_b" "$@"; }

# wait_for <file> <regex> <what>: up to 10 s for a line (a node's start banner)
wait_for() {
  for _ in $(seq 200); do grep -q "$2" "$1" 2>/dev/null && return 0; sleep 0.05; done
  bad "$3 did not start: $(tail -n 3 "$1")"
  return 1
}
# The nodes and relays run under SCHED_FIFO (the loggers below them; tests/support/
# realtime_priority.sh): each test measures a promise of the software (a watchdog or timeout
# within its bound, stability), so a realtime node gets the CPU before the machine's other work,
# as on a robot. At normal priority beside a CPU hog and other builds (tools/test_busy.sh) they
# waited 50 to 300 ms for a CPU, which the bounds do not allow for, and the 1 kHz loop of the
# ten-percent test went unstable from the delay.
# shellcheck source=../support/realtime_priority.sh
. "$(dirname "${BASH_SOURCE[0]}")/../support/realtime_priority.sh"
# start_plant <name> <arm-plant options...>: in namespace A; stderr in $tmp/<name>.err.
# Without a --max-command-age among the options the plant runs with none (0): the age rule
# (promise 7, 20 ms by default) refuses what a controller lagging on a loaded 2-core machine
# answers late, which would turn the tests of the other promises into tests of that one; its own
# test passes the limit.
start_plant() {
  local name=$1; shift
  local age=(--max-command-age 0) a
  for a in "$@"; do [ "$a" = --max-command-age ] && age=(); done
  # (ip netns exec, not in_a: ip execs the node, so $! is the node's pid and signals reach it)
  ip netns exec "$ns_a" "${node_prio[@]}" "$plant_bin" --scenario "$scenario" --lcm-url "$url" "${age[@]}" "$@" \
    2>"$tmp/$name.err" &
  last_pid=$!; safety_pids+=("$last_pid")
  wait_for "$tmp/$name.err" " session " "arm-plant ($name)"
}
# start_controller <name> [--no-wait] <arm-controller options...>: in namespace B
start_controller() {
  local name=$1; shift
  local w=1
  [ "${1:-}" = --no-wait ] && { w=0; shift; }
  ip netns exec "$ns_b" "${node_prio[@]}" "$controller_bin" --scenario "$scenario" --lcm-url "$url" --quiet "$@" 2>"$tmp/$name.err" &
  last_pid=$!; safety_pids+=("$last_pid")
  [ $w -eq 0 ] || wait_for "$tmp/$name.err" " session " "arm-controller ($name)"
}
# start_relay <name> <arm-relay options...>: bus A in namespace A, bus B in namespace B
start_relay() {
  local name=$1; shift
  "${node_prio[@]}" "$relay_bin" --from "$url" --to "$url" --netns-a "$ns_a" --netns-b "$ns_b" "$@" 2>"$tmp/$name.relay" &
  last_pid=$!; safety_pids+=("$last_pid")
  wait_for "$tmp/$name.relay" "^arm-relay: udpm" "arm-relay ($name)"
}
# start_logger <a|b> <log file>: arm-logger in that namespace, every channel of the arm. It is the
# tests' witness: it holds up to 100,000 received messages for its writer (lcm-logger, which these
# tests used before, drops at 30 and lost re-arming commands in the burst after a cut), and it runs
# at realtime priority (witness_prio, below the nodes) so that it keeps up on a loaded machine.
start_logger() {
  local ns=$ns_a
  [ "$1" = b ] && ns=$ns_b
  ip netns exec "$ns" "${witness_prio[@]}" "$logger_bin" -f --lcm-url "$url" --channel "$prefix/.*" "$2" \
    2>"$2.err" &
  last_pid=$!; safety_pids+=("$last_pid")
  wait_for "$2.err" "^arm-logger: recording" "arm-logger ($1)"
}
# stop_logger <pid>: SIGINT (arm-logger writes what it has received, flushes and exits)
stop_logger() { sleep 0.15; stop_pid "$1" INT; }
# check <mode> <args...>: safety_check, output in $tmp/check.out and on stdout
check() {
  "$check_bin" "$@" >"$tmp/check.out" 2>&1
  local rc=$?
  cp "$tmp/check.out" "$tmp/check.$1.out"
  sed 's/^/  /' "$tmp/check.out"
  return $rc
}
# val <key>: the value of key=... in the last check output
val() { sed -n "s/^$1=//p" "$tmp/check.out" | head -n 1; }
# relay_count <relay file> <direction> <channel suffix> <counter word>: from the relay's summary
relay_count() {
  grep "^arm-relay $2 $prefix/$3:" "$1" | sed -n "s/.*[:,] $4 \([0-9]*\).*/\1/p"
}
# few_unlogged: at most 5 % of the plant's states apply a command its logger dropped (measured
# 0 to 2 % on a loaded 2-core machine, bursts of replayed commands included); such states are not
# checked, except that a fallback exit through an unlogged command is a violation
few_unlogged() {
  local u s
  u=$(sed -n 's/^states_applying_unlogged_commands=//p' "$tmp/check.plant.out")
  s=$(sed -n 's/^states=//p' "$tmp/check.plant.out")
  if [ "$((u * 20))" -le "$s" ]; then ok "logger: $u of $s states apply a command it dropped (<= 5 %)"
  else bad "logger: $u of $s states apply a command it dropped (> 5 %): the log cannot witness the run"; fi
}
finish() {
  local ms=$(( ($(date +%s%N) - safety_t0) / 1000000 ))
  echo "$safety_name: $passes passed, $failures failed (${ms} ms wall)"
  [ "$failures" -eq 0 ]
}
