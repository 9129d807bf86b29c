#!/usr/bin/env bash
# Many arms in one process: aggregate lockstep control cycles per second of a fleet of N two-link
# arms (tests/launch/fleet_2link.yaml: PD + gravity at 1 kHz) on one memq:// bus, every plant,
# controller and planner node of every arm driven by one thread (arm-sim --arms N,
# launch/sim/fleet.hpp), for N = 1, 4, 16, 64. Each run simulates about the same number of steps
# in all (64 s of sim time divided among the arms), so each takes a second or two. The peer is the
# one-arm fleet of the same run: "vs 1 arm" is the aggregate rate at N divided by the rate at
# N = 1 (1.00: an extra arm costs what the first one does; one thread, so the rate per arm is the
# aggregate divided by N). "arms at 1 kHz" is how many such arms one thread could keep at real
# time (aggregate / 1000). Needs no network and no root.
#   bench/fleet_bench.sh [--build DIR] [--arms "1 4 16 64"] [--steps TOTAL] [--repetitions R]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build="$root/build" arms="1 4 16 64" total=64000 reps=3
die() { echo "fleet_bench: error: $*" >&2; exit 2; }
while [ $# -gt 0 ]; do
  case "$1" in
    --build) build="${2:?--build needs a directory}"; shift 2 ;;
    --arms) arms="${2:?--arms needs a list, e.g. \"1 4 16 64\"}"; shift 2 ;;
    --steps) total="${2:?--steps needs a number}"; shift 2 ;;
    --repetitions) reps="${2:?--repetitions needs a number}"; shift 2 ;;
    -h|--help) sed -n '2,11p' "$0"; exit 0 ;;
    *) die "unknown argument '$1' (see --help)" ;;
  esac
done
sim="$build/launch/sim/arm-sim"
[ -x "$sim" ] || die "$sim is missing; build it: cmake --build $build --target arm-sim"
scenario="$root/tests/launch/fleet_2link.yaml"
echo "== fleet: arm-sim --arms N on $scenario, $total steps in all per run, best of $reps" >&2
rows=() base=""
for n in $arms; do
  duration=$(awk -v t="$total" -v n="$n" 'BEGIN { printf "%.3f", t / n / 1000 }')
  best=0
  for r in $(seq 1 "$reps"); do
    line=$("$sim" "$scenario" --arms "$n" --duration "$duration" --quiet 2>&1 | grep "control cycles/s in all") ||
      die "arm-sim --arms $n failed"
    cps=$(sed -E 's/.* ([0-9]+) control cycles\/s in all.*/\1/' <<<"$line")
    echo "   [$r/$reps] $n arms: $line" >&2
    [ "$cps" -gt "$best" ] && best=$cps
  done
  [ -n "$base" ] || base=$best
  rows+=("$n $best")
done
printf '\n%-6s %16s %14s %10s %14s\n' arms "cycles/s (all)" "cycles/s/arm" "vs 1 arm" "arms at 1 kHz"
for row in "${rows[@]}"; do
  read -r n cps <<<"$row"
  awk -v n="$n" -v c="$cps" -v b="$base" \
    'BEGIN { printf "%-6d %16d %14.0f %10.2f %14.0f\n", n, c, c / n, c / b, c / 1000 }'
done
