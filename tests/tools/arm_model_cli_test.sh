#!/usr/bin/env bash
# arm-model on every shipped robot (text and JSON), and its one-line errors on bad input.
# Usage: arm_model_cli_test.sh <path to arm-model>
set -u
tool="$1"
failures=0
passes=0
out=$(mktemp)
trap 'rm -f "$out"' EXIT
check() {  # check <description> <command...>: the command must succeed
  local what="$1"; shift
  if "$@" >"$out" 2>&1; then passes=$((passes + 1)); else
    failures=$((failures + 1)); echo "FAIL: $what"; cat "$out"; fi
}
refuses() {  # refuses <description> <expected text> <args...>: non-zero exit, one line naming it
  local what="$1" expect="$2"; shift 2
  local err status
  err=$("$tool" "$@" 2>&1 >/dev/null); status=$?
  if [ $status -ne 0 ] && [ "$(printf '%s\n' "$err" | wc -l)" -eq 1 ] && [[ "$err" == *"$expect"* ]]; then
    passes=$((passes + 1))
  else
    failures=$((failures + 1)); echo "FAIL: $what (exit $status): $err"
  fi
}

for robot in $("$tool" --list); do
  check "$robot text" "$tool" "$robot"
  check "$robot json parses" bash -c "'$tool' '$robot' --json --bounds 50 | python3 -c 'import json,sys; d=json.load(sys.stdin); assert len(d[\"mass_matrix\"]) == len(d[\"q\"]) and \"nu_M\" in d[\"inertia_bounds\"]'"
done
[ "$("$tool" --list | wc -l)" -ge 4 ] && passes=$((passes + 1)) || { failures=$((failures + 1)); echo "FAIL: --list shows fewer than 4 robots"; }

refuses "unknown robot" "unknown robot 'r2d2'" r2d2
refuses "wrong joint count" "q has 3 entries but robot 'panda' has 7 joints" panda --q 0,0,0
refuses "NaN" "not finite" planar_2link --q 0,nan
refuses "not a number" "--q" planar_2link --q 0,abc
tmp=$(mktemp -d)
printf '<robot name="x"><link name="a">' > "$tmp/bad.urdf"
printf 'model: {urdf: bad.urdf}\n' > "$tmp/bad.yaml"
refuses "malformed URDF" "bad.urdf" "$tmp/bad.yaml"
rm -rf "$tmp"

echo "$passes passed, $failures failed"
[ $failures -eq 0 ]
