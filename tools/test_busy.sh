#!/usr/bin/env bash
# The wall-clock tests on a busy machine: runs the tests labelled wallclock (ctest -L wallclock:
# every test with realtime nodes, network namespaces, arm-relay or the browser) while a CPU hog
# with one worker per core runs beside them (stress-ng --cpu $(nproc), at the tests' priority),
# several runs in a row, and prints each run's time and result. With --full each run is the whole
# test command (tools/test.sh) under the hog instead. The hog is always stopped at exit (also on
# failure or Ctrl-C). docs/testing.md says what the tests tolerate and why.
#   tools/test_busy.sh                     3 runs of ctest -L wallclock under the hog
#   tools/test_busy.sh --runs 5            5 runs
#   tools/test_busy.sh --full --runs 1     tools/test.sh once under the hog
#   tools/test_busy.sh --record --note "two builds beside it"
#                                          also append the runs to docs/testing-results.md
# Options: --runs N (3), --full, --build DIR (a built tree; default build/, which tools/build.sh
#          brings up to date first unless --no-build), --no-build, --hog N (workers; default
#          nproc, 0 = no hog),
#          --record, --results FILE (docs/testing-results.md), --note TEXT (goes into the record).
# The per-run ctest output is in <build>/test-busy/run-<i>.log, the summary in
# <build>/test-busy/summary.txt. Needs stress-ng (tools/setup.sh). Exit status: 0 when every run
# passed, 1 when one failed, 2 for bad usage or a missing tool.
set -uo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
runs=3 full=0 build="$root/build" do_build=1 hog=$(nproc) record=0
results="$root/docs/testing-results.md" note=""
usage() { sed -n '2,/^set -uo/p' "$0" | sed '$d' | sed 's/^# \{0,1\}//'; }
while [[ $# -gt 0 ]]; do
  case "$1" in
    --runs) runs=${2:?--runs needs a number}; shift 2 ;;
    --full) full=1; shift ;;
    --build) build=${2:?--build needs a directory}; shift 2 ;;
    --no-build) do_build=0; shift ;;
    --hog) hog=${2:?--hog needs a number of workers}; shift 2 ;;
    --record) record=1; shift ;;
    --results) results=${2:?--results needs a file}; shift 2 ;;
    --note) note=${2:?--note needs a text}; shift 2 ;;
    -h|--help) usage; exit 0 ;;
    *) echo "test_busy: unknown option '$1' (see --help)" >&2; exit 2 ;;
  esac
done
[[ "$runs" =~ ^[1-9][0-9]*$ ]] || { echo "test_busy: --runs must be a whole number >= 1, got '$runs'" >&2; exit 2; }
[[ "$hog" =~ ^[0-9]+$ ]] || { echo "test_busy: --hog must be a whole number >= 0, got '$hog'" >&2; exit 2; }
if [ "$hog" -gt 0 ] && ! command -v stress-ng >/dev/null 2>&1; then
  echo "test_busy: stress-ng is not installed (tools/setup.sh installs it)" >&2; exit 2
fi
if [ "$full" -eq 1 ] && [ "$build" != "$root/build" ]; then
  echo "test_busy: --full runs tools/test.sh, which uses $root/build; --build does not apply" >&2; exit 2
fi

hog_pid=""
stop_hog() {
  if [ -n "$hog_pid" ]; then
    kill -TERM -- "-$hog_pid" 2>/dev/null
    wait "$hog_pid" 2>/dev/null
    hog_pid=""
  fi
}
trap stop_hog EXIT
trap 'exit 130' INT TERM

if [ "$full" -eq 0 ] && [ "$do_build" -eq 1 ] && [ "$build" = "$root/build" ]; then
  # (before the hog starts: the build is not what is measured)
  "$root/tools/build.sh" >/dev/null || { echo "test_busy: the build failed" >&2; exit 1; }
fi
[ "$full" -eq 1 ] || [ -f "$build/CTestTestfile.cmake" ] ||
  { echo "test_busy: $build is not a configured build directory (tools/build.sh)" >&2; exit 2; }
out="$build/test-busy"
mkdir -p "$out"

if [ "$hog" -gt 0 ]; then
  # setsid: its own process group, so that stop_hog ends stress-ng and every worker it forked.
  setsid stress-ng --cpu "$hog" --timeout 0 --quiet >"$out/hog.log" 2>&1 &
  hog_pid=$!
  sleep 1
  kill -0 "$hog_pid" 2>/dev/null || { echo "test_busy: stress-ng did not start: $(cat "$out/hog.log")" >&2; exit 2; }
  echo "test_busy: CPU hog: stress-ng --cpu $hog (pid $hog_pid) on $(nproc) cores"
else
  echo "test_busy: no hog (--hog 0)"
fi
what="ctest -L wallclock"
[ "$full" -eq 1 ] && what="tools/test.sh"
commit=$(git -C "$root" rev-parse --short HEAD 2>/dev/null || echo unknown)
dirty=$(git -C "$root" status --porcelain --untracked-files=no 2>/dev/null | head -c 1)
[ -n "$dirty" ] && commit="$commit (uncommitted changes)"

rows=() failed_runs=0
for i in $(seq 1 "$runs"); do
  log="$out/run-$i.log"
  load0=$(cut -d' ' -f1 /proc/loadavg)
  start=$(date +%s)
  if [ "$full" -eq 1 ]; then
    "$root/tools/test.sh" >"$log" 2>&1; rc=$?
  else
    ctest --test-dir "$build" -L wallclock --output-on-failure -j"$(nproc)" --timeout 600 \
      >"$log" 2>&1; rc=$?
  fi
  secs=$(( $(date +%s) - start ))
  load1=$(cut -d' ' -f1 /proc/loadavg)
  # ctest's tally lines ("100% tests passed, 0 tests failed out of 35"), one per suite
  tally=$(grep -E "tests passed, [0-9]+ tests? failed out of" "$log" |
    sed -E 's/.* ([0-9]+) tests? failed out of ([0-9]+).*/\1 \2/' |
    awk '{printf "%s%d of %d passed", (NR > 1 ? "; " : ""), $2 - $1, $2}')
  failed=$(grep -E "^[[:space:]]+[0-9]+ - .* \((Failed|Timeout|SEGFAULT|Subprocess|Exception|Not Run)" "$log" |
    sed -E 's/^[[:space:]]+[0-9]+ - //; s/ \(/ (/' | paste -sd',' - | sed 's/,/, /g')
  if [ "$rc" -eq 0 ]; then result="passed"; else result="FAILED (exit $rc)"; failed_runs=$((failed_runs + 1)); fi
  line="run $i/$runs: $what: $result in $((secs / 60)) min $((secs % 60)) s; ${tally:-no ctest tally}; load average ${load0} -> ${load1}"
  [ -n "$failed" ] && line="$line; failed: $failed"
  echo "test_busy: $line (log: $log)"
  rows+=("| $i | $what | $result | $((secs / 60)) min $((secs % 60)) s | ${tally:-none} | ${load0} -> ${load1} | ${failed:-none} |")
done
stop_hog

{
  echo "test_busy: $runs runs of $what beside stress-ng --cpu $hog on $(nproc) cores; commit $commit"
  for r in "${rows[@]}"; do echo "$r"; done
} >"$out/summary.txt"
echo "test_busy: $((runs - failed_runs)) of $runs runs passed (summary: $out/summary.txt)"

if [ "$record" -eq 1 ]; then
  if [ ! -f "$results" ]; then
    cat >"$results" <<'EOF'
# Wall-clock tests under load: results log

Written by `tools/test_busy.sh --record` (docs/testing.md says what the runs are and what the
tests tolerate). Each entry is one invocation: the runs in a row, each with its time, ctest's
tally, the 1-minute load average at its start and end, and the tests that failed. Newest last.
EOF
  fi
  {
    echo
    echo "## $(date -u '+%Y-%m-%d %H:%M UTC'): $runs x \`$what\` beside \`stress-ng --cpu $hog\`"
    echo
    echo "Commit $commit; $(nproc) cores.${note:+ $note}"
    echo
    echo "| run | command | result | time | ctest tally | load average | failed tests |"
    echo "|---|---|---|---|---|---|---|"
    for r in "${rows[@]}"; do echo "$r"; done
  } >>"$results"
  echo "test_busy: recorded in $results"
fi
[ "$failed_runs" -eq 0 ]
