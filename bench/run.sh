#!/usr/bin/env bash
# Builds the benchmarks in Release (in build/ at the repository root, or in the directory named
# by ARM_BENCH_BUILD_DIR) and runs them one after the other: the model library against KDL
# (model_bench), the plant against MuJoCo with the energy drift of both (plant_bench), the motion
# planner against OMPL's plain SimpleSetup (planner_bench: 100 reproducible random Panda queries), then the
# bus benchmarks (bench/bus_bench.sh: the LCM round trip against raw UDP and the lockstep
# closed loop across two processes against memq://, in a network namespace, as root) and the
# multi-host / many-arm ones (bench/hosts_bench.sh: one arm across three host namespaces on a
# bridge against one namespace, and aggregate lockstep cycles/s of 1, 4, 16, 64 arms on one bus,
# as root), then the in-process fleet (bench/fleet_bench.sh: 1, 4, 16, 64 arms on one memq://
# bus in one thread), then the launcher's arms on one shared group against one URL per arm
# (bench/arms_bench.sh: arm-launch --arms 1, 4, 16, 64 --bus shared|per-arm, as root). Each prints its side-by-side table last; each group's output also goes to
# its section of bench/RESULTS.md (ARM_BENCH_RESULTS names another file), headed by the date and
# the machine; a run of some groups keeps the other groups' sections.
#   bench/run.sh                                   everything
#   bench/run.sh --benchmark_filter=panda          model_bench and plant_bench only, filtered
#                                                  (a filter matches each program's own names,
#                                                  e.g. mass_matrix/panda/ours or step/rigid/mujoco_euler)
#   bench/run.sh --only bus                        only the bus benchmarks
#   bench/run.sh --only bus --repetitions 5        (other arguments go to bus_bench.sh, see its --help)
#   bench/run.sh --only model,plant
#   bench/run.sh --only planner                    only planner_bench
#   bench/run.sh --only hosts                      only bench/hosts_bench.sh
#   bench/run.sh --only fleet                      only bench/fleet_bench.sh (N arms in one
#                                                  process over memq://; needs no root)
#   bench/run.sh --only hosts --arms 1,4           (other arguments go to hosts_bench.sh, see its --help)
#   bench/run.sh --only arms                       only bench/arms_bench.sh (the launcher's
#                                                  arms, shared group vs one URL per arm; root)
# Arguments starting with --benchmark_ go to model_bench and plant_bench (Google Benchmark
# flags); every other argument goes to bus_bench.sh, or to hosts_bench.sh when the bus group is
# not selected (--only hosts).
set -euo pipefail
cd "$(dirname "$0")/.."
only="" gbench=() bus=()
while [ $# -gt 0 ]; do
  case "$1" in
    --only) only="${2:-}"; shift 2 || { echo "run.sh: error: --only needs model, plant, planner, bus, hosts, fleet, arms or a comma list" >&2; exit 2; } ;;
    --only=*) only="${1#*=}"; shift ;;
    --benchmark_*) gbench+=("$1"); shift ;;
    *) bus+=("$1"); shift ;;
  esac
done
want_model=1 want_plant=1 want_planner=1 want_bus=1 explicit_bus=0 want_hosts=1 explicit_hosts=0
want_fleet=1 want_arms=1 explicit_arms=0
if [ -n "$only" ]; then
  want_model=0 want_plant=0 want_planner=0 want_bus=0 want_hosts=0 want_fleet=0 want_arms=0
  IFS=',' read -ra parts <<<"$only"
  for p in "${parts[@]}"; do
    case "$p" in
      model) want_model=1 ;;
      plant) want_plant=1 ;;
      planner) want_planner=1 ;;
      bus) want_bus=1 explicit_bus=1 ;;
      hosts) want_hosts=1 explicit_hosts=1 ;;
      fleet) want_fleet=1 ;;
      arms) want_arms=1 explicit_arms=1 ;;
      *) echo "run.sh: error: --only takes model, plant, planner, bus, hosts, fleet, arms or a comma list of them, got '$p'" >&2; exit 2 ;;
    esac
  done
elif [ ${#gbench[@]} -gt 0 ]; then
  want_bus=0 want_planner=0 want_hosts=0 want_fleet=0 want_arms=0  # a Google Benchmark filter selects model_bench and plant_bench names
fi
if [ $want_hosts -eq 1 ] && [ "$(id -u)" -ne 0 ]; then
  if [ $explicit_hosts -eq 1 ]; then
    echo "run.sh: error: the hosts benchmarks need root (they make network namespaces); run as root" >&2
    exit 2
  fi
  want_hosts=0  # the note below covers both groups
fi
if [ $want_arms -eq 1 ] && [ "$(id -u)" -ne 0 ]; then
  if [ $explicit_arms -eq 1 ]; then
    echo "run.sh: error: the arms benchmark needs root (the launcher makes network namespaces); run as root" >&2
    exit 2
  fi
  want_arms=0
fi
if [ $want_bus -eq 1 ] && [ "$(id -u)" -ne 0 ]; then
  if [ $explicit_bus -eq 1 ]; then
    echo "run.sh: error: the bus benchmarks need root (they make a network namespace); run as root" >&2
    exit 2
  fi
  echo "run.sh: note: not root, so the bus and hosts benchmarks are skipped (they make network namespaces)" >&2
  want_bus=0
fi

tools/setup.sh
build="${ARM_BENCH_BUILD_DIR:-build}"
targets=()
[ $want_model -eq 0 ] || targets+=(model_bench)
[ $want_plant -eq 0 ] || targets+=(plant_bench)
[ $want_planner -eq 0 ] || targets+=(planner_bench)
[ $want_bus -eq 0 ] || targets+=(bus_roundtrip bus_lockstep_memq arm-plant arm-controller)
[ $want_hosts -eq 0 ] || targets+=(arm-plant arm-controller arm-planner)
[ $want_fleet -eq 0 ] || targets+=(arm-sim)
[ $want_arms -eq 0 ] || targets+=(arm-plant arm-controller arm-planner arm-logger arm-directory arm-scenario)
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$build" --target "${targets[@]}" -j2
# What each group prints also goes to its section of bench/RESULTS.md (or the file named by
# ARM_BENCH_RESULTS), headed by the date, the machine and the load average: the one place the
# latest figures are kept. A run that selected some groups replaces their sections and keeps the
# others' (bench/merge_results.py).
results="${ARM_BENCH_RESULTS:-bench/RESULTS.md}"
outputs=$(mktemp -d)
ran=() failed=0
run_group() {  # run_group <group> <command...>: runs it, its output to the screen and a file
  local group=$1 rc=0; shift
  echo "== $group: $(date -u '+%Y-%m-%dT%H:%M:%SZ'), load average $(cut -d' ' -f1-3 /proc/loadavg)" |
    tee "$outputs/$group.out"
  "$@" 2>&1 | tee -a "$outputs/$group.out" || rc=$?  # (pipefail: the benchmark's status)
  ran+=("$group=$outputs/$group.out:$rc")
  [ "$rc" -eq 0 ] || failed=1
}
finish_results() {
  local rc=$?
  [ "$rc" -ne 0 ] || rc=$failed
  {
    echo "Run on $(date -u '+%Y-%m-%d %H:%M UTC') by \`bench/run.sh${only:+ --only $only}\`."
    echo
    echo "- machine: $(nproc) cores, $(sed -n 's/^model name[[:space:]]*: //p' /proc/cpuinfo | head -n 1),"
    echo "  $(free -g | awk '/^Mem:/ {print $2}') GiB, $(. /etc/os-release && echo "$PRETTY_NAME"), $(uname -r)"
    echo "- compiler: $(c++ --version | head -n 1); build: Release in \`$build\`${gbench:+; filter: ${gbench[*]}}"
    echo "- load average at the end: $(cut -d' ' -f1-3 /proc/loadavg)"
  } >"$outputs/meta"
  if [ ${#ran[@]} -gt 0 ]; then
    python3 bench/merge_results.py "$results" "$outputs/meta" "${ran[@]}" &&
      echo "run.sh: figures of ${#ran[@]} group(s) written to $results"
  fi
  rm -rf "$outputs"
  exit "$rc"
}
trap finish_results EXIT
[ $want_model -eq 0 ] || run_group model "$build"/bench/model_bench "${gbench[@]}"
[ $want_plant -eq 0 ] || run_group plant "$build"/bench/plant_bench "${gbench[@]}"
[ $want_planner -eq 0 ] || run_group planner "$build"/bench/planner_bench
[ $want_bus -eq 0 ] || run_group bus bench/bus_bench.sh --build "$build" "${bus[@]}"
if [ $want_hosts -eq 1 ]; then
  if [ $want_bus -eq 1 ]; then run_group hosts bench/hosts_bench.sh --build "$build"; else run_group hosts bench/hosts_bench.sh --build "$build" "${bus[@]}"; fi
fi
[ $want_fleet -eq 0 ] || run_group fleet bench/fleet_bench.sh --build "$build"
[ $want_arms -eq 0 ] || run_group arms bench/arms_bench.sh --build "$build"
