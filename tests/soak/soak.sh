#!/usr/bin/env bash
# The soak test (README "Soak test"; documented, not in CI: it takes its full duration).
# arm-plant and arm-controller as separate processes over udpm:// in a network namespace this
# script creates (and always deletes), 1 kHz realtime on the Panda (tests/soak/soak_panda.yaml),
# with a set-point move and a law swap over the bus (armctl) every --swap-every seconds. It checks
#   - no message lost: every state the plant published was processed by the controller (no gap
#     in the state seq), and every command the controller sent reached the plant's gate
#     (applied + refused + re-sends ignored = sent); no swap refused;
#   - flat memory: each process's resident set grows by at most --rss-slack kB from the end of
#     the warm-up (--warmup s, when every law and buffer has been made once) to the end;
#   - the loop kept real time: the plant never fell behind (its realtime_overruns counter).
# Wall clock: scheduling is this test's subject (no state lost, no overrun), so it is strict and
# asks for a quiet machine (see --nice); it is not a ctest test and has no label.
# Output in --out DIR (default build/soak-<date>): rss.csv (time, plant kB, controller kB), the
# nodes' stderr, soak.png (gnuplot, if installed) and summary.txt.
#
#   tests/soak/soak.sh                        # 10 minutes
#   tests/soak/soak.sh --minutes 1 --warmup 20   # a quick look
# The nodes run at nice -10 (--nice) and ask for an 8 MB socket receive buffer (the URL's
# recv_buf_size; the kernel caps it at net.core.rmem_max, 4 MB on this machine): the soak
# measures the software, so a build or test run beside it must not starve them. (Measured at
# nice 0 with the default buffer on a 2-core machine loaded by a build and a test run: the plant
# fell behind real time 5 times in 10 min and the controller lost 93 of 600001 states.)
# Options: --minutes M (10), --swap-every S (30), --warmup S (60), --rss-slack KB (512),
#          --nice N (-10), --build DIR (build), --out DIR. Needs root, iproute2 ('ip netns').
# Exit status: 0 if every check held, 1 if one failed, 2 for bad usage or a missing tool.
set -uo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
minutes=10 swap_every=30 warmup=60 rss_slack=512 niceness=-10
build="$root/build" out=""
while [[ $# -gt 0 ]]; do
  case "$1" in
    --minutes) minutes="$2"; shift 2 ;;
    --swap-every) swap_every="$2"; shift 2 ;;
    --warmup) warmup="$2"; shift 2 ;;
    --rss-slack) rss_slack="$2"; shift 2 ;;
    --nice) niceness="$2"; shift 2 ;;
    --build) build="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    -h|--help) sed -n '2,26p' "$0"; exit 0 ;;
    *) echo "soak.sh: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done
for v in minutes swap_every warmup rss_slack; do
  [[ ${!v} =~ ^[0-9]+([.][0-9]+)?$ ]] || { echo "soak.sh: --${v//_/-} must be a positive number, got '${!v}'" >&2; exit 2; }
done
duration=$(awk -v m="$minutes" 'BEGIN { printf "%.3f", m * 60 }')
awk -v d="$duration" -v w="$warmup" 'BEGIN { exit !(w < d) }' ||
  { echo "soak.sh: --warmup ($warmup s) must be shorter than the run ($duration s)" >&2; exit 2; }
[[ $niceness =~ ^-?[0-9]+$ ]] || { echo "soak.sh: --nice must be an integer, got '$niceness'" >&2; exit 2; }
[ "$(id -u)" -eq 0 ] || { echo "soak.sh: needs root (it creates a network namespace)" >&2; exit 2; }
command -v ip >/dev/null || { echo "soak.sh: 'ip' (iproute2) not found: apt-get install iproute2" >&2; exit 2; }
plant_bin="$build/plant/node/arm-plant"
controller_bin="$build/controller/node/arm-controller"
armctl_bin="$build/tools/armctl/armctl"
for b in "$plant_bin" "$controller_bin" "$armctl_bin"; do
  [ -x "$b" ] || { echo "soak.sh: $b is not built: run tools/build.sh (or pass --build DIR)" >&2; exit 2; }
done
out=${out:-"$build/soak-$(date +%Y%m%d-%H%M%S)"}
mkdir -p "$out"
scenario="$root/tests/soak/soak_panda.yaml"
ns="armsoak_$$"
pids=()
skip() { echo "soak.sh: $*" >&2; exit 2; }
cleanup() {
  local p
  for p in "${pids[@]}"; do kill -TERM "$p" 2>/dev/null; done
  for p in "${pids[@]}"; do wait "$p" 2>/dev/null; done
  ip netns del "$ns" 2>/dev/null
}
trap cleanup EXIT
trap 'exit 130' INT TERM
# shellcheck source=../support/multicast_netns.sh
. "$root/tests/support/multicast_netns.sh"
make_multicast_netns "$ns" "$out"
url="$lcm_netns_url&recv_buf_size=8388608"

echo "soak: $minutes min at 1 kHz realtime, Panda, plant and controller in namespace $ns; output in $out"
ip netns exec "$ns" nice -n "$niceness" "$controller_bin" --scenario "$scenario" --lcm-url "$url" --quiet \
  2>"$out/controller.err" &
ctl=$!; pids+=("$ctl")
sleep 0.5
ip netns exec "$ns" nice -n "$niceness" "$plant_bin" --scenario "$scenario" --lcm-url "$url" --duration "$duration" \
  --progress 60 2>"$out/plant.err" &
plant=$!; pids+=("$plant")

rss() { sed -n 's/^VmRSS:[[:space:]]*\([0-9]*\) kB/\1/p' "/proc/$1/status" 2>/dev/null; }
echo "t_s,plant_rss_kB,controller_rss_kB" >"$out/rss.csv"
set_a="0.3,-0.5,0.2,-2.0,0.1,1.8,0.9"
set_b="-0.2,-0.9,-0.1,-2.4,-0.1,1.4,0.6"
t0=$(date +%s.%N)
next_sample=0 next_event=$swap_every events=0 ctl_failures=0 law=computed_torque
while kill -0 "$plant" 2>/dev/null; do
  now=$(awk -v a="$(date +%s.%N)" -v b="$t0" 'BEGIN { printf "%.1f", a - b }')
  if awk -v n="$now" -v s="$next_sample" 'BEGIN { exit !(n >= s) }'; then
    echo "$now,$(rss "$plant"),$(rss "$ctl")" >>"$out/rss.csv"
    next_sample=$((next_sample + 5))
    if (( next_sample % 60 == 0 )); then
      echo "soak: $now s of $duration s, RSS plant $(rss "$plant") kB, controller $(rss "$ctl") kB, $events bus events"
    fi
  fi
  if awk -v n="$now" -v e="$next_event" -v d="$duration" 'BEGIN { exit !(n >= e && e < d - 5) }'; then
    # even events move the set point, odd ones swap the law (the arm is at rest by then)
    if (( events % 2 == 0 )); then
      sp=$set_a; (( events % 4 == 0 )) && sp=$set_b
      ip netns exec "$ns" "$armctl_bin" --lcm-url "$url" --prefix panda set-point -- "$sp" \
        >>"$out/armctl.out" 2>&1 || ctl_failures=$((ctl_failures + 1))
    else
      if [ "$law" = computed_torque ]; then
        law=pd_gravity
        gains=()  # K1, K2 diagonals [N m/rad], [N m s/rad] as in hotswap_panda.yaml
        for k in 100 100 100 100 20 20 10; do gains+=(--gain "kp=$k"); done
        for k in 20 20 20 20 3 3 1; do gains+=(--gain "kd=$k"); done
      else
        law=computed_torque; gains=(--gain kp=100 --gain kd=20)
      fi
      ip netns exec "$ns" "$armctl_bin" --lcm-url "$url" --prefix panda select "$law" "${gains[@]}" \
        >>"$out/armctl.out" 2>&1 || ctl_failures=$((ctl_failures + 1))
    fi
    events=$((events + 1))
    next_event=$(awk -v e="$next_event" -v s="$swap_every" 'BEGIN { print e + s }')
  fi
  sleep 0.2
done
wait "$plant"; plant_rc=$?
sleep 0.3
kill -TERM "$ctl" 2>/dev/null; wait "$ctl"; ctl_rc=$?
pids=()

failures=0
ok() { echo "ok: $*" | tee -a "$out/summary.txt"; }
bad() { failures=$((failures + 1)); echo "FAIL: $*" | tee -a "$out/summary.txt"; }
: >"$out/summary.txt"
plant_line=$(grep "^arm-plant: .* steps" "$out/plant.err" | tail -n 1)
ctl_line=$(grep "^arm-controller: .* cycles" "$out/controller.err" | tail -n 1)
[ "$plant_rc" -eq 0 ] && ok "arm-plant ran its $duration s and exited 0" || bad "arm-plant exited $plant_rc: $(tail -n 3 "$out/plant.err")"
[ "$ctl_rc" -eq 0 ] && ok "arm-controller exited 0 on SIGTERM" || bad "arm-controller exited $ctl_rc: $(tail -n 3 "$out/controller.err")"
num() { sed -n "s/.*$1 \([0-9]*\).*/\1/p" <<<"$2" | head -n 1; }
states=$(sed -n 's/.* \([0-9]*\) states (.*/\1/p' <<<"$plant_line")
applied=$(num "commands applied" "$plant_line")
refused=$(sed -n 's/.*commands applied [0-9]* \/ refused \([0-9]*\).*/\1/p' <<<"$plant_line")
ignored=$(num "re-sends ignored" "$plant_line")
overruns=$(sed -n 's/.*fell behind real time \([0-9]*\) times.*/\1/p' <<<"$plant_line")
cycles=$(sed -n 's/.*: \([0-9]*\) cycles.*/\1/p' <<<"$ctl_line")
sent=$(num "commands sent" "$ctl_line")
missed=$(num "states missed" "$ctl_line")
swaps=$(sed -n 's/.*(swaps \([0-9]*\), refused \([0-9]*\)).*/\1 \2/p' <<<"$ctl_line")
echo "plant:      $plant_line" | tee -a "$out/summary.txt"
echo "controller: $ctl_line" | tee -a "$out/summary.txt"
if [ -z "$states" ] || [ -z "$sent" ]; then
  bad "could not read the nodes' summary lines (see $out/*.err)"
else
  [ "$missed" = 0 ] && ok "states: $states published, $cycles processed, 0 gaps in the seq" ||
    bad "states: $missed lost of $states (gaps in the seq the controller saw)"
  reached=$((applied + refused + ignored))
  # The plant stops after publishing its last state; the controller's answer to it comes when
  # no plant is there to count it, so it is not a lost command.
  last=0
  [ "$cycles" = "$states" ] && [ "$reached" = $((sent - 1)) ] && last=1
  [ $((reached + last)) = "$sent" ] && ok "commands: $sent sent, $reached reached the plant ($applied applied, $refused refused, $ignored re-sends ignored)$([ $last = 1 ] && echo ", and 1 answered the last state after the plant had stopped")" ||
    bad "commands: $sent sent, $reached reached the plant: $((sent - reached)) lost"
  [ "$refused" = 0 ] && ok "no command refused" || bad "$refused commands refused (see $out/plant.err)"
  read -r nswaps nrefused <<<"$swaps"
  [ "${nrefused:-1}" = 0 ] && ok "law swaps: $nswaps activations, 0 refused; $events bus events, $ctl_failures armctl failures" ||
    bad "law swaps refused: ${nrefused:-?} (armctl failures $ctl_failures, see $out/armctl.out)"
  [ "$ctl_failures" = 0 ] || bad "$ctl_failures armctl calls failed (see $out/armctl.out)"
  [ -z "$overruns" ] && ok "the plant never fell behind real time" || bad "the plant fell behind real time $overruns times"
fi
# flat memory: the largest RSS after the warm-up against the RSS at the end of the warm-up
for col in 2 3; do
  who=plant; [ $col = 3 ] && who=controller
  read -r base peak last < <(awk -F, -v c=$col -v w="$warmup" 'NR > 1 && $c != "" {
      if ($1 >= w && base == "") base = $c
      if (base != "" && $c > peak) peak = $c
      last = $c }
    END { print base, peak, last }' "$out/rss.csv")
  if [ -z "$base" ]; then bad "$who: no RSS sample after the $warmup s warm-up"; continue; fi
  growth=$((peak - base))
  [ "$growth" -le "$rss_slack" ] && ok "$who memory flat: RSS $base kB after the warm-up, peak $peak kB, end $last kB (growth $growth kB <= $rss_slack kB)" ||
    bad "$who memory grew: RSS $base kB after the warm-up, peak $peak kB (growth $growth kB > $rss_slack kB)"
done
if command -v gnuplot >/dev/null; then
  gnuplot <<EOF 2>/dev/null && echo "plot: $out/soak.png"
set terminal pngcairo size 900,500
set output "$out/soak.png"
set datafile separator ","
set title "Soak: resident memory, Panda at 1 kHz realtime ($minutes min)"
set xlabel "time [s]"; set ylabel "RSS [kB]"; set key bottom right
set arrow from $warmup, graph 0 to $warmup, graph 1 nohead dt 2
plot "$out/rss.csv" every ::1 using 1:2 with lines lw 2 title "arm-plant", \
     "" every ::1 using 1:3 with lines lw 2 title "arm-controller"
EOF
fi
echo "soak: $failures check(s) failed; summary in $out/summary.txt"
[ "$failures" -eq 0 ]
