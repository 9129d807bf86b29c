#!/usr/bin/env bash
# The multi-host and many-arm bus benchmarks: lockstep control cycles per
# second (plant steps per wall second, from each arm-plant's summary line) of the real arm-plant
# and arm-controller (7-DOF Panda, rigid plant, computed_torque, as bench/bus_bench.sh) as
# separate processes over udpm://, in network namespaces this script makes and always deletes:
#   1. hosts: one arm, with the plant, the controller and the planner each in its own "host"
#      namespace joined by veths to a bridge (tests/support/hosts_netns.sh, ttl=1; the layout of
#      arm-launch --hosts), against the same three processes in one namespace (lo only, ttl=0);
#   2. arms: aggregate cycles/s of N arms in one namespace (N arm-plants and N arm-controllers,
#      every arm on its own prefix; no planner, no logger), for N = 1, 4, 16, 64, side by side:
#      every arm on one shared group, and every arm on a group and port of its own (the URLs of
#      arm-launch --bus per-arm: launch/arm_launch/arms.py).
# Cycles/s = (states of a long run - states of a run of a tenth of its cycles) / (difference of
# their wall times, from starting the plants to the last plant's exit), so start-up cancels (as
# far as it takes the same time in both runs). Each repetition runs every variant; the tables
# give the median over repetitions and the min-max spread. Needs root (ip netns) and the
# binaries of <build dir>.
#   usage: bench/hosts_bench.sh [--build DIR] [--repetitions N] [--cycles N] [--seconds S]
#                               [--arms LIST] [--only hosts|arms]
#   --build DIR       build directory holding plant/node/, controller/node/, planner/node/ (default build)
#   --repetitions N   repetitions of every variant (default 1)
#   --cycles N        lockstep cycles of the long run of the hosts benchmark (default 20000; the
#                     short run has N/10); the arms benchmark's short run has max(30, N/10/arms)
#                     cycles per arm
#   --seconds S       the arms benchmark's long run gets as many more cycles per arm as the short
#                     run's rate gives in S more seconds of wall time (default 3; at least three
#                     times the short run's), so that 64 arms take seconds, not minutes
#   --arms LIST       the arm counts of the arms benchmark, comma-separated (default 1,4,16,64)
#   --only X          only the hosts or only the arms benchmark
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build="$root/build" reps=1 cycles=20000 seconds=3 arms_list="1,4,16,64" only=""
while [ $# -gt 0 ]; do
  case "$1" in
    --build) build="$2"; shift 2 ;;
    --build=*) build="${1#*=}"; shift ;;
    --repetitions) reps="$2"; shift 2 ;;
    --repetitions=*) reps="${1#*=}"; shift ;;
    --cycles) cycles="$2"; shift 2 ;;
    --cycles=*) cycles="${1#*=}"; shift ;;
    --seconds) seconds="$2"; shift 2 ;;
    --seconds=*) seconds="${1#*=}"; shift ;;
    --arms) arms_list="$2"; shift 2 ;;
    --arms=*) arms_list="${1#*=}"; shift ;;
    --only) only="$2"; shift 2 ;;
    --only=*) only="${1#*=}"; shift ;;
    -h|--help) sed -n '2,/^set -euo/p' "$0" | sed '$d; s/^# \{0,1\}//'; exit 0 ;;
    *) echo "hosts_bench.sh: error: unknown argument '$1' (hosts_bench.sh --help lists the options)" >&2; exit 2 ;;
  esac
done
die() { echo "hosts_bench.sh: error: $*" >&2; exit 2; }
for v in reps cycles seconds; do
  [[ "${!v}" =~ ^[1-9][0-9]*$ ]] || die "--${v/reps/repetitions} must be a positive whole number, got '${!v}'"
done
[ "$cycles" -ge 1000 ] || die "--cycles must be at least 1000 (the short run has a tenth), got $cycles"
[[ "$arms_list" =~ ^[1-9][0-9]*(,[1-9][0-9]*)*$ ]] || die "--arms takes a comma list of arm counts (1,4,16), got '$arms_list'"
case "$only" in ""|hosts|arms) ;; *) die "--only must be hosts or arms, got '$only'" ;; esac
[ "$(id -u)" -eq 0 ] || die "needs root to make network namespaces (ip netns add); run it as root"
command -v ip >/dev/null 2>&1 || die "'ip' (Debian package iproute2) is not installed"
case "$build" in /*) ;; *) build="$PWD/$build" ;; esac
plant="$build/plant/node/arm-plant" controller="$build/controller/node/arm-controller"
planner="$build/planner/node/arm-planner"
for b in "$plant" "$controller" "$planner"; do
  [ -x "$b" ] || die "$b is missing; build it: cmake --build $build --target arm-plant arm-controller arm-planner"
done

base="armhosts_bench_$$"
one="${base}_one"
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
  for ns in $(ip netns list | awk '{print $1}' | grep "^$base" || true); do
    # anything still in our namespaces was started by this script
    for p in $(ip netns pids "$ns" 2>/dev/null); do kill -KILL "$p" 2>/dev/null || true; done
    ip netns del "$ns" 2>/dev/null || true
  done
  rm -rf "$tmp"
}
trap cleanup EXIT
trap 'exit 130' INT TERM
skip() { die "$* (the benchmarks need network namespaces)"; }
# shellcheck source=../tests/support/multicast_netns.sh
. "$root/tests/support/multicast_netns.sh"
# shellcheck source=../tests/support/hosts_netns.sh
. "$root/tests/support/hosts_netns.sh"
make_multicast_netns "$one" "$tmp"
make_hosts_netns "$base" 3 "$tmp"

results="$tmp/results.txt"
: >"$results"
say() { echo "$*" >&2; }
load() { cut -d' ' -f1-3 /proc/loadavg; }
started=$(date '+%Y-%m-%d %H:%M')
load_start=$(load)
say "hosts benchmarks: $reps repetitions, namespaces $one and $base-h1..h3 (bridge in $base-sw), load average $load_start ($(nproc) CPUs)"

gains=(--law computed_torque --gain kp=100 --gain kd=20)
ready="0,-0.785,0,-2.356,0,1.571,0.785"  # the Panda's ready pose: the loop moves the arm there
printf 'plant: {motors: false, flexible: false, friction: false, fallback: {kp: 30.0, kd: 3.0}}\n' >"$tmp/rigid.yaml"

start_bg() {  # start_bg <namespace> <log> <cmd...>: in the background; sets $bg
  local ns="$1" log="$2"; shift 2
  ip netns exec "$ns" "$@" >"$log" 2>&1 &
  bg=$!; pids+=("$bg")
}
wait_banner() {  # wait_banner <seconds> <log...>: until every log has the node's start banner
  local limit="$1" f; shift
  local deadline=$(( $(date +%s) + limit ))
  for f in "$@"; do
    until grep -q ' session ' "$f" 2>/dev/null; do
      [ "$(date +%s)" -lt "$deadline" ] || die "a node did not start within $limit s: $f: $(tail -n 2 "$f")"
      sleep 0.05
    done
  done
}

# Arm i's URL: <url> itself, or with <url> = per-arm, the group and port of its own that
# arm-launch --bus per-arm gives it (launch/arm_launch/arms.py arm_url, ttl=0).
arm_url() {  # arm_url <url|per-arm> <i>
  if [ "$1" = per-arm ]; then
    echo "udpm://239.255.$((77 + $2 / 250)).$((1 + $2 % 250)):$((7668 + $2))?ttl=0"
  else
    echo "$1"
  fi
}

# One lockstep run: N arms (prefix bench_<i>), each arm-plant with <steps> cycles; the
# controllers in <ctl ns>, the plants in <plant ns>, a planner per arm in <planner ns> if given;
# <url> per-arm: every arm on its own (arm_url).
# Prints "<total states> <re-sends> <wall seconds>" (from starting the plants to the last exit).
lockstep_run() {
  local n="$1" steps="$2" tag="$3" plant_ns="$4" ctl_ns="$5" planner_ns="$6" bus="$7"
  local i url logs=() node_pids=() plant_pids=()
  for i in $(seq 0 $((n - 1))); do
    url=$(arm_url "$bus" "$i")
    start_bg "$ctl_ns" "$tmp/$tag.ctrl.$i.log" "$controller" --robot panda --lcm-url "$url" --prefix "bench_$i" \
      --clock lockstep "${gains[@]}" --set-point "$ready"
    node_pids+=("$bg"); logs+=("$tmp/$tag.ctrl.$i.log")
    if [ -n "$planner_ns" ]; then
      start_bg "$planner_ns" "$tmp/$tag.plan.$i.log" "$planner" --robot panda --lcm-url "$url" --prefix "bench_$i"
      node_pids+=("$bg"); logs+=("$tmp/$tag.plan.$i.log")
    fi
  done
  wait_banner $((10 + n / 2)) "${logs[@]}"
  sleep 0.3
  local duration t0 t1
  duration=$(awk -v n="$steps" 'BEGIN { printf "%.3f", n * 0.001 }')  # plant.dt = 1 ms
  t0=$(date +%s%N)
  for i in $(seq 0 $((n - 1))); do
    url=$(arm_url "$bus" "$i")
    ip netns exec "$plant_ns" "$plant" --robot panda --lcm-url "$url" --prefix "bench_$i" --clock lockstep \
      --duration "$duration" --scenario "$tmp/rigid.yaml" --quiet 2>"$tmp/$tag.plant.$i.log" &
    plant_pids+=($!); pids+=($!)
  done
  local failed=0
  for i in $(seq 0 $((n - 1))); do wait "${plant_pids[$i]}" || failed=$((i + 1)); done
  t1=$(date +%s%N)
  [ $failed -eq 0 ] || die "arm-plant $((failed - 1)) ($tag) failed: $(tail -n 3 "$tmp/$tag.plant.$((failed - 1)).log")"
  for p in "${node_pids[@]}"; do kill -TERM "$p" 2>/dev/null || true; done
  for p in "${node_pids[@]}"; do stop_pid "$p"; done
  local states=0 resends=0 s x summary
  for i in $(seq 0 $((n - 1))); do
    summary=$(grep ' steps (' "$tmp/$tag.plant.$i.log" | tail -n 1)
    s=$(sed -n 's/.* \([0-9]*\) states (\([0-9]*\) re-sent).*/\1/p' <<<"$summary")
    x=$(sed -n 's/.* \([0-9]*\) states (\([0-9]*\) re-sent).*/\2/p' <<<"$summary")
    [ -n "$s" ] || die "no summary line from arm-plant $i ($tag): $(tail -n 3 "$tmp/$tag.plant.$i.log")"
    states=$((states + s)); resends=$((resends + x))
  done
  echo "$states $resends $(awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.6f", (b - a) / 1e9 }')"
}

measure() {  # measure <label> <arms> <steps per arm|auto> <plant ns> <ctl ns> <planner ns> <url>
  local label="$1" n="$2" steps="$3" short; shift 3
  if [ "$steps" = auto ]; then short=$(( cycles / 10 / n )); [ "$short" -ge 30 ] || short=30
  else short=$((steps / 10)); fi
  read -r s1 x1 t1 < <(lockstep_run "$n" "$short" "$label.short" "$@")
  [ -n "${t1:-}" ] || die "$label: the short run failed (see above)"
  if [ "$steps" = auto ]; then
    # As many more cycles as the short run's rate (start-up included, so an underestimate) gives
    # in --seconds of wall time; at least three times the short run's.
    steps=$(awk -v s="$s1" -v t="$t1" -v n="$n" -v w="$seconds" -v sh="$short" \
      'BEGIN { l = sh + int(s / t * w / n); if (l < 3 * sh) l = 3 * sh; print l }')
    say "  short run: $s1 states in ${t1} s; long run: $steps cycles per arm"
  fi
  read -r s2 x2 t2 < <(lockstep_run "$n" "$steps" "$label.long" "$@")
  [ -n "${t2:-}" ] || die "$label: the long run failed (see above)"
  awk -v l="$label" -v n="$n" -v s1="$s1" -v s2="$s2" -v t1="$t1" -v t2="$t2" -v x="$((x1 + x2))" \
    'BEGIN { printf "RESULT %s arms=%d cps=%.1f cycles=%d seconds=%.6f resends=%d short_s=%.4f long_s=%.4f\n",
             l, n, (s2 - s1) / (t2 - t1), s2 - s1, t2 - t1, x, t1, t2 }' >>"$results"
  tail -n 1 "$results" | sed "s/^/  /" >&2
}

IFS=',' read -ra arm_counts <<<"$arms_list"
for r in $(seq 1 "$reps"); do
  if [ "$only" != arms ]; then
    say "== [$r/$reps] 1 arm, one namespace (lo, ttl=0): plant, controller, planner; $((cycles / 10)) and $cycles cycles"
    measure one_ns 1 "$cycles" "$one" "$one" "$one" "$lcm_netns_url"
    say "== [$r/$reps] 1 arm, three hosts (plant on h1, controller on h2, planner on h3; bridge, ttl=1)"
    measure three_hosts 1 "$cycles" "$base-h1" "$base-h2" "$base-h3" "$lcm_hosts_url"
  fi
  if [ "$only" != hosts ]; then
    for n in "${arm_counts[@]}"; do
      say "== [$r/$reps] $n arms on one shared group (one namespace): $n arm-plants + $n arm-controllers"
      measure "arms_shared_$n" "$n" auto "$one" "$one" "" "$lcm_netns_url"
      say "== [$r/$reps] $n arms, each on a group and port of its own (one namespace)"
      measure "arms_perarm_$n" "$n" auto "$one" "$one" "" per-arm
    done
  fi
done

cp "$results" "$build/bench/hosts_results.txt" 2>/dev/null || true
echo
echo "Hosts and arms benchmarks, $started, $(nproc) CPUs ($(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //')),"
echo "load average $load_start at the start, $(load) at the end; unpinned; 7-DOF Panda, rigid plant, computed_torque, lockstep"
python3 - "$results" <<'EOF'
import re, statistics, sys
rows = {}
for line in open(sys.argv[1]):
    m = re.match(r"RESULT (\S+) arms=(\d+) cps=([\d.]+) .*resends=(\d+)", line)
    if m:
        rows.setdefault(m.group(1), []).append((int(m.group(2)), float(m.group(3)), int(m.group(4))))
def fmt(label):
    v = [c for _, c, _ in rows[label]]
    med = statistics.median(v)
    return med, ("%.0f" % med) + ("" if len(v) == 1 else " (%.0f-%.0f)" % (min(v), max(v)))
if "one_ns" in rows and "three_hosts" in rows:
    a, sa = fmt("one_ns"); b, sb = fmt("three_hosts")
    print()
    print("| 1 arm (plant, controller, planner) | cycles/s | us/cycle | / one namespace | re-sent states |")
    print("|---|---:|---:|---:|---:|")
    print("| one namespace, lo, ttl=0 | %s | %.0f | 1 | %d |" % (sa, 1e6 / a, sum(x for *_, x in rows["one_ns"])))
    print("| three host namespaces, veth + bridge, ttl=1 | %s | %.0f | %.2f | %d |"
          % (sb, 1e6 / b, b / a, sum(x for *_, x in rows["three_hosts"])))
counts = sorted({rows[k][0][0] for k in rows if k.startswith("arms_")})
if counts:
    def cell(kind, n):
        k = "arms_%s_%d" % (kind, n)
        return (fmt(k), sum(x for *_, x in rows[k])) if k in rows else (None, None)
    base = {kind: cell(kind, counts[0])[0] for kind in ("shared", "perarm")}
    one = "%d arm%s" % (counts[0], "" if counts[0] == 1 else "s")
    print()
    print("| arms (plant + controller each) | shared group: aggregate cycles/s | / %s | re-sent "
          "| own group per arm: aggregate cycles/s | / %s | re-sent | own / shared |" % (one, one))
    print("|---:|---:|---:|---:|---:|---:|---:|---:|")
    for n in counts:
        line = "| %d" % n
        meds = {}
        for kind in ("shared", "perarm"):
            f, x = cell(kind, n)
            if f is None or base[kind] is None:
                line += " | - | - | -"
                continue
            meds[kind] = f[0]
            line += " | %s | %.2f | %d" % (f[1], f[0] / base[kind][0], x)
        line += " | %s |" % ("%.2f" % (meds["perarm"] / meds["shared"]) if len(meds) == 2 else "-")
        print(line)
EOF
