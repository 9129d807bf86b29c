#!/usr/bin/env bash
# arm-law-check: examples/custom_law's plugin passes every check (exit 0, one PASS line per
# check); a plugin whose law breaks a rule gets FAIL naming what failed (exit 1); a plugin of
# another interface version, an unknown law or check exit 2 with one line.
#   usage: arm_law_check_cli_test.sh <arm-law-check> <good plugin> <nonconforming plugin>
#          <wrong-version plugin>
# wallclock: no (in-process checks on the plant library; no bus, no node)
set -u
tool="$1" good="$2" nonconforming="$3" wrong="$4"
passes=0 failures=0
ok() { passes=$((passes + 1)); }
bad() { failures=$((failures + 1)); echo "FAIL: $*"; }
refuses() {  # refuses <description> <expected text> <args...>
  local what="$1" expect="$2"; shift 2
  local err status
  err=$("$tool" "$@" 2>&1 >/dev/null); status=$?
  if [ $status -eq 2 ] && [ "$(printf '%s\n' "$err" | wc -l)" -eq 1 ] && [[ "$err" == *"$expect"* ]]; then
    ok
  else
    bad "$what (exit $status): $err"
  fi
}

out=$("$tool" --plugin "$good"); status=$?
if [ $status -eq 0 ] && [ "$(grep -c '^  PASS ' <<<"$out")" -eq 5 ] &&
   grep -q "^bounded_spring_pd (plugin $good)" <<<"$out" &&
   grep -q "1 law(s), 5 check(s): 5 passed, 0 failed" <<<"$out"; then ok; else
  bad "the good plugin (exit $status): $out"; fi

out=$("$tool" --plugin "$nonconforming"); status=$?
if [ $status -eq 1 ] && grep -q "^  FAIL describes_itself" <<<"$out" &&
   grep -q "parameter 'kp' has no unit" <<<"$out"; then ok; else
  bad "the nonconforming plugin (exit $status): $out"; fi

out=$("$tool" --plugin "$good" --law bounded_spring_pd --check describes_itself); status=$?
if [ $status -eq 0 ] && grep -q "1 law(s), 1 check(s): 1 passed" <<<"$out"; then ok; else
  bad "--law --check (exit $status): $out"; fi

refuses "wrong interface version" "was built against plugin interface version 2" --plugin "$wrong"
refuses "unknown law" "unknown law 'nope'" --plugin "$good" --law nope
refuses "unknown check" "unknown check 'nope'" --plugin "$good" --check nope

echo "$passes passed, $failures failed"
[ "$failures" -eq 0 ]
