#!/usr/bin/env bash
# arm-controller --plugin: a loaded plugin's law is listed and configured like a built-in one;
# a plugin of another interface version, one without its registration function, one whose law
# takes a built-in name and a missing file are refused with one line naming the file and exit 2.
# Nothing runs on the bus: every case ends before the node's first state (memq://, lockstep).
#   usage: arm_controller_plugin_cli_test.sh <arm-controller> <good plugin> <wrong-version plugin>
#          <plugin without registration> <colliding plugin>
set -u
tool="$1" good="$2" wrong="$3" noreg="$4" colliding="$5"
passes=0 failures=0
refuses() {  # refuses <description> <expected text> <args...>
  local what="$1" expect="$2"; shift 2
  local err status
  err=$("$tool" "$@" 2>&1 >/dev/null); status=$?
  if [ $status -eq 2 ] && [ "$(printf '%s\n' "$err" | wc -l)" -eq 1 ] && [[ "$err" == *"$expect"* ]]; then
    passes=$((passes + 1))
  else
    failures=$((failures + 1)); echo "FAIL: $what (exit $status): $err"
  fi
}

laws=$("$tool" --plugin "$good" --list-laws)
if [[ "$laws" == *bounded_spring_pd* && "$laws" == *pd_gravity* ]]; then passes=$((passes + 1)); else
  failures=$((failures + 1)); echo "FAIL: --plugin --list-laws: $laws"; fi
if "$tool" --list-laws | grep -qx bounded_spring_pd; then
  failures=$((failures + 1)); echo "FAIL: bounded_spring_pd is listed without --plugin"
else passes=$((passes + 1)); fi

run=(--robot planar_2link --lcm-url memq:// --clock lockstep)
refuses "wrong interface version" \
  "--plugin: plugin '$wrong' was built against plugin interface version 2, but this program has version 1" \
  "${run[@]}" --plugin "$wrong"
refuses "no registration function" "plugin '$noreg': no symbol arm_controller_plugin_register" \
  "${run[@]}" --plugin "$noreg"
refuses "name of a built-in law" "law 'pd_gravity' is already registered" \
  "${run[@]}" --plugin "$colliding"
refuses "missing file" "plugin 'no/such/lib.so': no such file" "${run[@]}" --plugin no/such/lib.so
refuses "the same plugin twice" "law 'bounded_spring_pd' is already registered" \
  "${run[@]}" --plugin "$good" --plugin "$good"
# The plugin law's parameters are validated like a built-in law's, naming the parameter.
refuses "plugin law's bad gain" "parameter 'width'" \
  "${run[@]}" --plugin "$good" --law bounded_spring_pd --gain width=-1
refuses "plugin law without the plugin" "unknown law 'bounded_spring_pd'" \
  "${run[@]}" --law bounded_spring_pd

echo "$passes passed, $failures failed"
[ "$failures" -eq 0 ]
