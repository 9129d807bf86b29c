#!/usr/bin/env bash
# The bus benchmarks, on loopback multicast inside a network namespace this script
# makes and always deletes (tests/support/multicast_netns.sh; only lo, ttl=0):
#   1. round trip state -> command -> state side between two processes: bus_roundtrip lcm-ping
#      (a 7-DOF Panda arm_state_t out, the arm_command_t answering it back) against the real
#      arm-controller (computed_torque) and against lcm-echo (the same LCM path without the law),
#      side by side with a raw UDP ping-pong of the same datagram sizes (udp-ping / udp-echo);
#   2. lockstep closed-loop throughput, the real arm-plant (--clock lockstep) and arm-controller
#      (computed_torque) as two processes over udpm://, for the rigid and the default plant,
#      against the same loop in one process over memq:// (bus_lockstep_memq).
# Each repetition runs every variant back to back; the tables give the median over repetitions
# and the min-max spread. Needs root (ip netns) and the binaries of <build dir>.
#   usage: bench/bus_bench.sh [--build DIR] [--repetitions N] [--count N] [--steps N]
#                             [--pin split|none] [--only roundtrip|throughput] [--handle-timeout]
#   --build DIR       build directory holding bench/, plant/node/, controller/node/ (default build)
#   --repetitions N   repetitions of every variant (default 3)
#   --count N         measured round trips per ping run (default 20000, after 2000 of warm-up)
#   --steps N         lockstep cycles of the long throughput run (default 20000; the short run
#                     whose wall time is subtracted has N/10)
#   --pin split|none  split (default): the state side on CPU 0, the answering side on CPU 1, for
#                     every variant alike; none: the scheduler places them
#   --only X          only the round-trip or only the throughput benchmark
#   --handle-timeout  also measure LCM with the state side waiting in handleTimeout() instead of
#                     ppoll() + handleTimeout(0)
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build="$root/build" reps=3 count=20000 steps=20000 pin=split only="" handle_timeout=0
while [ $# -gt 0 ]; do
  case "$1" in
    --build) build="$2"; shift 2 ;;
    --build=*) build="${1#*=}"; shift ;;
    --repetitions) reps="$2"; shift 2 ;;
    --repetitions=*) reps="${1#*=}"; shift ;;
    --count) count="$2"; shift 2 ;;
    --count=*) count="${1#*=}"; shift ;;
    --steps) steps="$2"; shift 2 ;;
    --steps=*) steps="${1#*=}"; shift ;;
    --pin) pin="$2"; shift 2 ;;
    --pin=*) pin="${1#*=}"; shift ;;
    --only) only="$2"; shift 2 ;;
    --only=*) only="${1#*=}"; shift ;;
    --handle-timeout) handle_timeout=1; shift ;;
    -h|--help) sed -n '2,/^set -euo/p' "$0" | sed '$d; s/^# \{0,1\}//'; exit 0 ;;
    *) echo "bus_bench.sh: error: unknown argument '$1' (bus_bench.sh --help lists the options)" >&2; exit 2 ;;
  esac
done
die() { echo "bus_bench.sh: error: $*" >&2; exit 2; }
for v in reps count steps; do
  [[ "${!v}" =~ ^[1-9][0-9]*$ ]] || die "--${v/reps/repetitions} must be a positive whole number, got '${!v}'"
done
[ "$steps" -ge 100 ] || die "--steps must be at least 100 (the short run has steps/10 cycles), got $steps"
case "$pin" in split|none) ;; *) die "--pin must be split or none, got '$pin'" ;; esac
case "$only" in ""|roundtrip|throughput) ;; *) die "--only must be roundtrip or throughput, got '$only'" ;; esac
[ "$(id -u)" -eq 0 ] || die "needs root to make a network namespace (ip netns add); run it as root, or run bench/run.sh --only model,plant"
command -v ip >/dev/null 2>&1 || die "'ip' (Debian package iproute2) is not installed"
case "$build" in /*) ;; *) build="$PWD/$build" ;; esac
roundtrip="$build/bench/bus_roundtrip" memq="$build/bench/bus_lockstep_memq"
plant="$build/plant/node/arm-plant" controller="$build/controller/node/arm-controller"
needed=("$roundtrip" "$controller")  # the round trip; the report is printed by bus_roundtrip too
[ "$only" = roundtrip ] || needed+=("$memq" "$plant")
for b in "${needed[@]}"; do
  [ -x "$b" ] || die "$b is missing; build it: cmake --build $build --target bus_roundtrip bus_lockstep_memq arm-plant arm-controller"
done

ns="armbus_bench_$$_${RANDOM}"
tmp=$(mktemp -d)
pids=()
stop_pid() {  # TERM, then KILL if it is still there
  [ -n "$1" ] || return 0
  if kill -0 "$1" 2>/dev/null; then
    kill -TERM "$1" 2>/dev/null || true
    for _ in 1 2 3 4 5 6 7 8 9 10; do kill -0 "$1" 2>/dev/null || break; sleep 0.05; done
    kill -KILL "$1" 2>/dev/null || true
  fi
  wait "$1" 2>/dev/null || true
}
cleanup() {
  for p in "${pids[@]}"; do stop_pid "$p"; done
  # anything still in the namespace was started by this script (it made the namespace)
  for p in $(ip netns pids "$ns" 2>/dev/null); do kill -KILL "$p" 2>/dev/null || true; done
  ip netns del "$ns" 2>/dev/null || true
  rm -rf "$tmp"
}
trap cleanup EXIT
trap 'exit 130' INT TERM
skip() { die "$* (the bus benchmarks need network namespaces)"; }
# shellcheck source=../tests/support/multicast_netns.sh
. "$root/tests/support/multicast_netns.sh"
make_multicast_netns "$ns" "$tmp"
url="$lcm_netns_url"

a=() b=()  # the state side's and the answering side's CPU
if [ "$pin" = split ]; then
  if [ "$(nproc)" -ge 2 ]; then a=(taskset -c 0) b=(taskset -c 1); else
    echo "note: one CPU only, --pin split runs unpinned" >&2; pin=none; fi
fi
in_ns() { ip netns exec "$ns" "$@"; }
start_bg() {  # start_bg <log> <cmd...>: in the namespace, in the background; sets $bg
  local log="$1"; shift
  # (ip netns exec and taskset exec the program, so $! is its pid and TERM reaches it)
  ip netns exec "$ns" "$@" >"$log" 2>&1 &
  bg=$!; pids+=("$bg")
}
results="$tmp/results.txt"
: >"$results"
say() { echo "$*" >&2; }
load() { cut -d' ' -f1-3 /proc/loadavg; }
started=$(date '+%Y-%m-%d %H:%M')
load_start=$(load)
say "bus benchmarks: $reps repetitions, pin $pin, namespace $ns, load average $load_start ($(nproc) CPUs)"

prefix=bench
gains=(--law computed_torque --gain kp=100 --gain kd=20)
ready="0,-0.785,0,-2.356,0,1.571,0.785"  # the Panda's ready pose: the loop moves the arm there

ping_pair() {  # ping_pair <label> <echo cmd...> -- <ping args...>
  local label="$1"; shift
  local echo_cmd=() ping_args=()
  while [ "$1" != "--" ]; do echo_cmd+=("$1"); shift; done; shift
  ping_args=("$@")
  start_bg "$tmp/$label.echo.log" "${b[@]}" "${echo_cmd[@]}"
  local echo_pid=$bg
  sleep 0.7  # subscribed (LCM's self-test) before the first state
  kill -0 "$echo_pid" 2>/dev/null || die "$label: the answering side did not start: $(cat "$tmp/$label.echo.log")"
  if ! in_ns "${a[@]}" "${ping_args[@]}" --label "$label" --count "$count" >>"$results" 2>"$tmp/$label.ping.log"; then
    cat "$tmp/$label.ping.log" >&2; die "$label: the state side failed (answering side: $(tail -n 3 "$tmp/$label.echo.log"))"
  fi
  grep -v '^  ' "$tmp/$label.ping.log" >&2 || true
  stop_pid "$echo_pid"
  tail -n 1 "$results" | sed "s/^/  /" >&2
}

run_roundtrip() {
  local r="$1"
  say "== [$r/$reps] round trip: raw UDP"
  ping_pair raw_udp "$roundtrip" udp-echo --prefix "$prefix" -- "$roundtrip" udp-ping --prefix "$prefix"
  say "== [$r/$reps] round trip: LCM, lcm-echo"
  ping_pair lcm_echo "$roundtrip" lcm-echo --lcm-url "$url" --prefix "$prefix" -- \
    "$roundtrip" lcm-ping --lcm-url "$url" --prefix "$prefix"
  say "== [$r/$reps] round trip: LCM, arm-controller computed_torque"
  ping_pair lcm_controller "$controller" --robot panda --lcm-url "$url" --prefix "$prefix" \
    --clock lockstep "${gains[@]}" --quiet -- "$roundtrip" lcm-ping --lcm-url "$url" --prefix "$prefix"
  if [ "$handle_timeout" -eq 1 ]; then
    say "== [$r/$reps] round trip: LCM, lcm-echo, state side in handleTimeout"
    ping_pair lcm_echo_handle "$roundtrip" lcm-echo --lcm-url "$url" --prefix "$prefix" -- \
      "$roundtrip" lcm-ping --lcm-url "$url" --prefix "$prefix" --wait handle-timeout
    say "== [$r/$reps] round trip: LCM, arm-controller, state side in handleTimeout"
    ping_pair lcm_controller_handle "$controller" --robot panda --lcm-url "$url" --prefix "$prefix" \
      --clock lockstep "${gains[@]}" --quiet -- "$roundtrip" lcm-ping --lcm-url "$url" --prefix "$prefix" \
      --wait handle-timeout
  fi
}

printf 'plant: {motors: false, flexible: false, friction: false, fallback: {kp: 30.0, kd: 3.0}}\n' >"$tmp/rigid.yaml"
printf 'plant: {fallback: {kp: 30.0, kd: 3.0}}\n' >"$tmp/default.yaml"  # the default plant (gains only silence a warning)

# One two-process lockstep run of <cycles> cycles; prints "<states> <re-sends> <wall seconds>".
# The wall time runs from launching arm-plant to its exit, so it includes start-up; the caller
# subtracts a short run's.
lockstep_run() {
  local kind="$1" cycles="$2" tag="$3"
  start_bg "$tmp/$tag.ctrl.log" "${b[@]}" "$controller" --robot panda --lcm-url "$url" --prefix "$prefix" \
    --clock lockstep "${gains[@]}" --set-point "$ready" --quiet
  local ctrl_pid=$bg
  sleep 0.7
  kill -0 "$ctrl_pid" 2>/dev/null || die "arm-controller did not start: $(cat "$tmp/$tag.ctrl.log")"
  local t0 t1 duration
  duration=$(awk -v n="$cycles" 'BEGIN { printf "%.3f", n * 0.001 }')  # plant.dt = 1 ms
  t0=$(date +%s%N)
  if ! in_ns "${a[@]}" "$plant" --robot panda --lcm-url "$url" --prefix "$prefix" --clock lockstep \
    --duration "$duration" --scenario "$tmp/$kind.yaml" --quiet 2>"$tmp/$tag.plant.log"; then
    cat "$tmp/$tag.plant.log" >&2; die "arm-plant ($kind, $cycles cycles) failed"
  fi
  t1=$(date +%s%N)
  stop_pid "$ctrl_pid"
  local summary states resends
  summary=$(grep ' steps (' "$tmp/$tag.plant.log" | tail -n 1)
  states=$(sed -n 's/.* \([0-9]*\) states (\([0-9]*\) re-sent).*/\1/p' <<<"$summary")
  resends=$(sed -n 's/.* \([0-9]*\) states (\([0-9]*\) re-sent).*/\2/p' <<<"$summary")
  [ -n "$states" ] || die "no summary line from arm-plant: $(tail -n 3 "$tmp/$tag.plant.log")"
  grep -q 'law faults 0' "$tmp/$tag.ctrl.log" || say "  warning: arm-controller reported law faults: $(tail -n 1 "$tmp/$tag.ctrl.log")"
  echo "$states $resends $(awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.6f", (b - a) / 1e9 }')"
}

run_throughput() {
  local r="$1" kind short long
  for kind in rigid default; do
    say "== [$r/$reps] lockstep, $kind plant: arm-plant + arm-controller over udpm:// ($((steps / 10)) and $steps cycles)"
    read -r s1 x1 t1 < <(lockstep_run "$kind" $((steps / 10)) "$kind.short.$r")
    read -r s2 x2 t2 < <(lockstep_run "$kind" "$steps" "$kind.long.$r")
    awk -v k="$kind" -v s1="$s1" -v s2="$s2" -v t1="$t1" -v t2="$t2" -v x="$((x1 + x2))" \
      'BEGIN { printf "RESULT cycles/udpm_%s cps=%.1f cycles=%d seconds=%.6f resends=%d short_s=%.4f long_s=%.4f\n",
               k, (s2 - s1) / (t2 - t1), s2 - s1, t2 - t1, x, t1, t2 }' >>"$results"
    tail -n 1 "$results" | sed "s/^/  /" >&2
    say "== [$r/$reps] lockstep, $kind plant: one process over memq:// ($steps cycles)"
    in_ns "${a[@]}" "$memq" --label "memq_$kind" --scenario "$tmp/$kind.yaml" --steps "$steps" \
      --set-point "$ready" >>"$results" 2>"$tmp/memq.$kind.$r.log" ||
      { cat "$tmp/memq.$kind.$r.log" >&2; die "bus_lockstep_memq ($kind) failed"; }
    tail -n 1 "$results" | sed "s/^/  /" >&2
  done
}

for r in $(seq 1 "$reps"); do
  [ "$only" = throughput ] || run_roundtrip "$r"
  [ "$only" = roundtrip ] || run_throughput "$r"
done

cp "$results" "$build/bench/bus_results.txt"
echo
echo "Bus benchmarks, $started, $(nproc) CPUs ($(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //')),"
if [ "$pin" = split ]; then where="state side on CPU 0, answering side on CPU 1"; else where="unpinned"; fi
echo "load average $load_start at the start, $(load) at the end; pinning: $pin ($where)"
echo "(the RESULT lines of this run: $build/bench/bus_results.txt)"
"$roundtrip" report "$results"
