#!/usr/bin/env bash
# One LCM URL per arm against one shared group: aggregate sim seconds per wall second of N arms
# run by the launcher (launch/arm-launch --arms N, lockstep, the pendulum scenario
# launch/scenarios/pd_setpoint_pendulum.yaml: an arm-plant, an arm-controller and an arm-planner
# per arm, one arm-logger recording every arm), for N = 1, 4, 16, 64, with --bus shared (every
# arm on udpm://239.255.76.67:7667: every process receives every arm's datagrams) and --bus
# per-arm (arm i on its own group and port), side by side in one run.
# Rate = N x (D_long - D_short) / (W_long - W_short): two runs per cell, of D_short and D_long s
# of sim time per arm, W the wall time from the plants' start to the last plant's end (the
# launcher's "plants:" line), so the plants' start-up cancels. D_long is 3 s for one arm and
# less for more arms (--sim-total S of sim time in all, default 16; at least --min-duration);
# D_short is a quarter of it. "vs 1 arm" divides by the 1-arm rate of the same bus mode (the
# goal: >= 1.0 at 16 arms, >= 0.8 at 64 with per-arm URLs); "per-arm / shared" is the ratio of
# the two columns. "re-sent" counts the states the plants sent again because no command came
# within their re-send timeout (a datagram lost, or a controller not scheduled in time), both
# runs; "overflow" the datagrams the kernel dropped for a full socket receive buffer in the
# run's namespace (the launcher's "UDP in namespace" line), both runs: re-sent states with no
# overflow were late answers, not lost ones. Needs
# root (the launcher's network namespaces) and the launcher's programs in <build dir>.
#   usage: bench/arms_bench.sh [--build DIR] [--arms "1 4 16 64"] [--sim-total S]
#                              [--min-duration S] [--buses "shared per-arm"]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build="$root/build" arms="1 4 16 64" total=16 min_duration=0.2 buses="shared per-arm"
die() { echo "arms_bench: error: $*" >&2; exit 2; }
while [ $# -gt 0 ]; do
  case "$1" in
    --build) build="${2:?--build needs a directory}"; shift 2 ;;
    --arms) arms="${2:?--arms needs a list, e.g. \"1 4 16 64\"}"; shift 2 ;;
    --sim-total) total="${2:?--sim-total needs seconds}"; shift 2 ;;
    --min-duration) min_duration="${2:?--min-duration needs seconds}"; shift 2 ;;
    --buses) buses="${2:?--buses needs a list}"; shift 2 ;;
    -h|--help) sed -n '2,/^set -euo/p' "$0" | sed '$d' | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) die "unknown argument '$1' (see --help)" ;;
  esac
done
[ "$(id -u)" -eq 0 ] || die "needs root (the launcher makes network namespaces)"
case "$build" in /*) ;; *) build="$PWD/$build" ;; esac
for b in plant/node/arm-plant controller/node/arm-controller planner/node/arm-planner \
         tools/arm_logger/arm-logger tools/arm_directory/arm-directory launch/sim/arm-scenario; do
  [ -x "$build/$b" ] || die "$build/$b is missing; build it (tools/build.sh)"
done
for b in $buses; do case "$b" in shared|per-arm) ;; *) die "--buses takes shared and/or per-arm, got '$b'" ;; esac; done
scenario="$root/launch/scenarios/pd_setpoint_pendulum.yaml"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
load() { cut -d' ' -f1-3 /proc/loadavg; }
echo "== arms: arm-launch --arms N --bus shared|per-arm on ${scenario#"$root"/} (lockstep; plant, controller, planner per arm; one logger), load average $(load), $(nproc) CPUs" >&2

# Where the CPU time goes: samples /proc every 0.1 s while a run goes and keeps, per process of
# the run's programs, its newest user + system time and context switches; prints one line per
# program at the end (what a process spent in its last 0.1 s is missed, and a process that lived
# less than that may be missed altogether: the plants of short runs).
sampler() {
  python3 - "$1" "$2" <<'PY'
import os, sys, time
stop, netns = sys.argv[1], "/run/netns/" + sys.argv[2]
ns_ino = None
progs = ("arm-plant", "arm-controller", "arm-planner", "arm-logger", "arm-directory")
seen = {}
tick = os.sysconf("SC_CLK_TCK")
while not os.path.exists(stop):
    if ns_ino is None:
        try:
            ns_ino = os.stat(netns).st_ino  # only the run's own processes (other runs may be about)
        except OSError:
            time.sleep(0.05)
            continue
    for pid in os.listdir("/proc"):
        if not pid.isdigit():
            continue
        try:
            with open("/proc/%s/stat" % pid) as f:
                st = f.read()
            comm = st[st.index("(") + 1:st.rindex(")")]
            if comm not in progs or os.stat("/proc/%s/ns/net" % pid).st_ino != ns_ino:
                continue
            fields = st[st.rindex(")") + 2:].split()
            cpu = (int(fields[11]) + int(fields[12])) / tick
            ctx = 0
            with open("/proc/%s/status" % pid) as f:
                for line in f:
                    if "ctxt_switches" in line:  # voluntary and nonvoluntary
                        ctx += int(line.split()[-1])
            seen[pid] = (comm, cpu, ctx)
        except (OSError, ValueError, IndexError):
            pass
    time.sleep(0.1)
tot = {}
for comm, cpu, ctx in seen.values():
    c = tot.setdefault(comm, [0, 0.0, 0])
    c[0] += 1; c[1] += cpu; c[2] += ctx
print("cpu " + "; ".join("%s x%d %.2f s, %d switches" % (k, v[0], v[1], v[2])
                         for k, v in sorted(tot.items())))
PY
}

# run <arms> <bus> <duration per arm> [profile]: prints "<wall s> <re-sent> <overflow>" from the launcher's
# output; with profile, the sampler's line goes to $tmp/cpu.txt
run() {
  local n="$1" bus="$2" d="$3" profile="${4:-}" out="$tmp/run.err" spid="" name="armbench$$_${n}_${profile:-s}"
  rm -f "$tmp/stop"
  if [ -n "$profile" ]; then sampler "$tmp/stop" "$name" >"$tmp/cpu.txt" & spid=$!; fi
  "$root/launch/arm-launch" --build-dir "$build" --arms "$n" --bus "$bus" --duration "$d" --netns-name "$name" \
    --progress 0 --no-report --start-timeout $((30 + n)) --log "$tmp/run.lcm" "$scenario" \
    >/dev/null 2>"$out" || { touch "$tmp/stop"; tail -n 20 "$out" >&2; die "arm-launch --arms $n --bus $bus failed"; }
  touch "$tmp/stop"
  [ -z "$spid" ] || wait "$spid"
  local wall resent overflow
  wall=$(sed -n 's/.* sim time in \([0-9.]*\) s of wall time (from the plants.*/\1/p' "$out" | tail -n 1)
  [ -n "$wall" ] || { tail -n 20 "$out" >&2; die "no 'plants:' line from arm-launch --arms $n --bus $bus"; }
  resent=$(sed -n 's/.* states (\([0-9]*\) re-sent).*/\1/p' "$out" | awk '{ s += $1 } END { print s + 0 }')
  overflow=$(sed -n 's/.* datagrams received, \([0-9]*\) dropped for a full receive buffer.*/\1/p' "$out" |
    awk '{ s += $1 } END { print s + 0 }')
  echo "$wall $resent $overflow"
}

declare -A rate resends overflows cpu
for n in $arms; do
  long=$(awk -v t="$total" -v n="$n" -v m="$min_duration" \
    'BEGIN { d = t / n; if (d > 3) d = 3; if (d < m) d = m; printf "%.3f", d }')
  short=$(awk -v d="$long" 'BEGIN { printf "%.3f", d / 4 }')
  for bus in $buses; do
    read -r w1 x1 o1 < <(run "$n" "$bus" "$short")
    read -r w2 x2 o2 < <(run "$n" "$bus" "$long" profile)
    r=$(awk -v n="$n" -v a="$short" -v b="$long" -v w1="$w1" -v w2="$w2" \
      'BEGIN { dw = w2 - w1; if (dw <= 0) dw = w2; printf "%.3f", n * (b - a) / dw }')
    rate[$n,$bus]=$r resends[$n,$bus]=$((x1 + x2)) overflows[$n,$bus]=$((o1 + o2))
    echo "   $n arms, --bus $bus: ${short} s per arm in $w1 s, ${long} s per arm in $w2 s of wall time: $r sim s per wall s; $((x1 + x2)) states re-sent; $((o1 + o2)) datagrams dropped for a full receive buffer" >&2
    cpu[$n,$bus]="$(cat "$tmp/cpu.txt")"
    echo "     long run, $(cat "$tmp/cpu.txt") (whole run: start-up included)" >&2
  done
done

echo
echo "arms: aggregate sim s per wall s (arm-launch --arms N, pendulum, lockstep, logger on); load average $(load) at the end"
printf '%-5s' arms
for bus in $buses; do printf ' %14s %9s %8s %9s' "$bus" "vs 1 arm" re-sent overflow; done
[ "$(wc -w <<<"$buses")" -eq 2 ] && printf ' %17s' "per-arm / shared"
echo
first=${arms%% *}
for n in $arms; do
  printf '%-5d' "$n"
  for bus in $buses; do
    awk -v r="${rate[$n,$bus]}" -v b="${rate[$first,$bus]}" -v x="${resends[$n,$bus]}" \
      -v o="${overflows[$n,$bus]}" 'BEGIN { printf " %14.3f %9.2f %8d %9d", r, r / b, x, o }'
  done
  if [ "$(wc -w <<<"$buses")" -eq 2 ]; then
    awk -v a="${rate[$n,per-arm]}" -v s="${rate[$n,shared]}" 'BEGIN { printf " %17.2f", a / s }'
  fi
  echo
done
last=${arms##* }
echo
echo "where the CPU goes at $last arms (the long run, sampled from /proc; 2 x its wall time is what two CPUs give):"
for bus in $buses; do echo "  --bus $bus: ${cpu[$last,$bus]}"; done
