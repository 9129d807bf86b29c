#!/usr/bin/env bash
# Builds the libFuzzer harnesses of tests/fuzz with clang (ARM_FUZZ=ON: address, undefined and
# fuzzer instrumentation) in build-fuzz/ and runs each for a few seconds on its seed corpus.
#
#   tools/fuzz.sh                    every message harness and seq_streams, 5 s each
#   tools/fuzz.sh --quick --seconds 3   the CI run (ctest): the message harnesses that need no
#                                    robot model (all but task_objective_t, planner_request_t,
#                                    obstacle_t), so clang builds no model or objective library,
#                                    and seq_streams (sequences of seq jumps and replays)
#   tools/fuzz.sh --all              every harness (adds the robot, URDF, DH, scenario and log
#                                    loaders; the scenario harness builds the control, plant and
#                                    planning libraries under clang, which CI has no time for)
#   tools/fuzz.sh --all --seconds 300 -j 1    the long run (README "Fuzzing")
#   tools/fuzz.sh --seconds 60 msg_arm_command_t log_reader    named harnesses only
#   tools/fuzz.sh --quick --seconds 2 --prebuilt build-asan   the CI run (the sanitized suite's
#                                    ctest): the harnesses tools/sanitize.sh built, no build here
#
# Options: --seconds N (per harness), --all, --quick, --build DIR (default build-fuzz), -j N (build jobs,
# default 2; fuzzing runs one harness at a time), --prebuilt DIR (a built tree whose harnesses are
# libFuzzer binaries: the sanitized clang tree; nothing is configured or built). New inputs go to
# DIR/corpus/<harness>/ (--prebuilt: DIR/fuzz-work/corpus/<harness>/), crashes to
# DIR/artifacts/<harness>/; the repository's seeds (tests/fuzz/corpus/<harness>/) are only read.
# Exit status: 0 if no harness found anything, 1 otherwise (the crashing inputs are listed).
set -euo pipefail

root=$(cd "$(dirname "$0")/.." && pwd)
seconds=5
all=0
quick=0
build="$root/build-fuzz"
jobs=2
prebuilt=""
names=()
while [[ $# -gt 0 ]]; do
  case "$1" in
    --seconds) seconds="$2"; shift 2 ;;
    --all) all=1; shift ;;
    --quick) quick=1; shift ;;
    --build) build="$2"; shift 2 ;;
    -j) jobs="$2"; shift 2 ;;
    --prebuilt) prebuilt="$2"; shift 2 ;;
    -h|--help) sed -n '2,/^set -euo/p' "$0" | sed '$d'; exit 0 ;;
    -*) echo "fuzz.sh: unknown option $1" >&2; exit 2 ;;
    *) names+=("$1"); shift ;;
  esac
done

for tool in clang clang++; do
  command -v "$tool" >/dev/null || { echo "fuzz.sh: $tool not found (apt-get install clang)" >&2; exit 2; }
done
launcher=()
if command -v ccache >/dev/null; then
  launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
fi

t0=$(date +%s)
if [[ -n $prebuilt ]]; then
  bins="$prebuilt/tests/fuzz"
  [[ -d $bins ]] || { echo "fuzz.sh: $prebuilt has no tests/fuzz (build it first: tools/sanitize.sh --build-only)" >&2; exit 2; }
  build="$prebuilt/fuzz-work"
fi
bins=${bins:-$build/tests/fuzz}
mkdir -p "$build"
[[ -n $prebuilt ]] || cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release -DCMAKE_C_COMPILER=clang \
  -DCMAKE_CXX_COMPILER=clang++ -DARM_FUZZ=ON -DARM_BUILD_BENCH=OFF -DARM_WERROR=ON \
  "${launcher[@]}" >"$build/configure.log" 2>&1 || { cat "$build/configure.log"; exit 2; }

if [[ ${#names[@]} -eq 0 ]]; then
  for f in "$root"/messages/*.lcm; do
    t=$(basename "$f" .lcm)
    if [[ $quick -eq 1 && " task_objective_t planner_request_t obstacle_t " == *" $t "* ]]; then
      continue
    fi
    names+=("msg_$t")
  done
  names+=(seq_streams)  # the sequence scripts (no robot model: cheap, in the quick run too)
  if [[ $all -eq 1 ]]; then names+=(robot_file dh_table urdf log_reader scenario); fi
fi
targets=()
for n in "${names[@]}"; do targets+=("fuzz_$n"); done
if [[ -z $prebuilt ]]; then
  cmake --build "$build" -j "$jobs" --target "${targets[@]}"
else
  for t in "${targets[@]}"; do
    [[ -x $bins/$t ]] || { echo "fuzz.sh: $bins/$t is not built" >&2; exit 2; }
    # A harness linked with the standalone driver (a GCC tree) would run its inputs once and exit 0.
    help=$("$bins/$t" -help=1 2>&1 || true)
    [[ $help == *"Usage:"* ]] ||
      { echo "fuzz.sh: $bins/$t is not a libFuzzer binary (use the sanitized clang tree)" >&2; exit 2; }
  done
fi
t1=$(date +%s)

failed=()
for n in "${names[@]}"; do
  work="$build/corpus/$n"
  artifacts="$build/artifacts/$n/"
  mkdir -p "$work" "$artifacts"
  log="$build/fuzz_$n.log"
  echo "== $n: ${seconds} s"
  extra=()
  # urdfdom's parseURDF leaks on some malformed documents (tests/fuzz/corpus/
  # crash-urdfdom-leak-on-malformed-urdf): not this project's code, so leaks are not findings here.
  if [[ $n == urdf ]]; then extra=(-detect_leaks=0); fi
  if ! "$bins/fuzz_$n" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 "${extra[@]}" \
      -print_final_stats=1 -artifact_prefix="$artifacts" "$work" "$root/tests/fuzz/corpus/$n" \
      >"$log" 2>&1; then
    failed+=("$n")
    grep -E "ERROR|SUMMARY|Test unit written|escaped" "$log" | head -20 || true
  else
    grep -E "stat::number_of_executed_units|cov:" "$log" | tail -2 || true
  fi
done
t2=$(date +%s)
echo "fuzz.sh: configure+build $((t1 - t0)) s, fuzzing $((t2 - t1)) s, ${#names[@]} harnesses"
if [[ ${#failed[@]} -gt 0 ]]; then
  echo "fuzz.sh: findings in: ${failed[*]} (inputs under $build/artifacts/)" >&2
  exit 1
fi
