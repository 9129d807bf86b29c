#!/usr/bin/env bash
# --plugin on the tools that name laws, with arm-controller's meaning and messages: armctl laws
# lists a loaded plugin's law and its parameters; arm-lyapunov analyses it (its Lyapunov function
# at the start, exit 1 "no certificate" as the law gives no envelope); a missing file or a plugin
# of another interface version is refused by armctl, arm-lyapunov and arm-viewer with one line
# "<tool>: error: --plugin: ..." naming the file, exit 2. Without --plugin the law is unknown.
# Nothing runs on a bus (armctl laws and the refusals end before one is opened).
#   usage: tools_plugin_cli_test.sh <armctl> <arm-lyapunov> <arm-viewer> <good plugin>
#          <wrong-version plugin>
set -u
armctl="$1" lyap="$2" viewer="$3" good="$4" wrong="$5"
passes=0 failures=0
ok() { passes=$((passes + 1)); }
bad() { failures=$((failures + 1)); echo "FAIL: $*"; }
refuses() {  # refuses <description> <expected text> <program> <args...>
  local what="$1" expect="$2"; shift 2
  local err status
  err=$("$@" 2>&1 >/dev/null); status=$?
  if [ $status -eq 2 ] && [ "$(printf '%s\n' "$err" | wc -l)" -eq 1 ] && [[ "$err" == *"$expect"* ]]; then
    ok
  else
    bad "$what (exit $status): $err"
  fi
}

# armctl laws: the plugin's law beside the built-in ones, with its parameters.
out=$("$armctl" laws --plugin "$good" 2>&1); rc=$?
if [ $rc -eq 0 ] && grep -q '^bounded_spring_pd (' <<<"$out" && grep -q '^pd_gravity (' <<<"$out"; then
  ok; else bad "armctl laws --plugin: exit $rc: $out"; fi
out=$("$armctl" laws bounded_spring_pd --plugin "$good" 2>&1); rc=$?
if [ $rc -eq 0 ] && grep -Eq '^  width +scalar +\[rad\]' <<<"$out" && [ "$(grep -c '^[a-z]' <<<"$out")" -eq 1 ]; then
  ok; else bad "armctl laws bounded_spring_pd --plugin: exit $rc: $out"; fi
# One file per --plugin (as arm-controller's): the law after it is the positional, not a plugin.
out=$("$armctl" laws --plugin "$good" bounded_spring_pd 2>&1); rc=$?
if [ $rc -eq 0 ] && [ "$(grep -c '^[a-z]' <<<"$out")" -eq 1 ] && grep -q '^bounded_spring_pd (' <<<"$out"; then
  ok; else bad "armctl laws --plugin FILE LAW: exit $rc: $out"; fi
if "$armctl" laws | grep -q '^bounded_spring_pd'; then bad "armctl laws lists the plugin's law without --plugin"; else ok; fi
refuses "armctl laws: plugin law without the plugin" "unknown law 'bounded_spring_pd'" \
  "$armctl" laws bounded_spring_pd
refuses "armctl laws: missing file" "armctl: error: --plugin: plugin 'no/such/lib.so': no such file" \
  "$armctl" laws --plugin no/such/lib.so
refuses "armctl laws: wrong interface version" \
  "armctl: error: --plugin: plugin '$wrong' was built against plugin interface version 2" \
  "$armctl" laws --plugin "$wrong"

# arm-lyapunov: the plugin law's own certificate. At rest with |e(0)| = e0 = 0.1 rad split over
# the 2 joints, V = sum kp c^2 log cosh(e_j / c) (sec. 4.2.2's potential, no kinetic term);
# compared to 1e-9 relative: the same closed form in double precision, only rounding apart.
lyap_args=(planar_2link --plugin "$good" --law bounded_spring_pd --gain kp=20 --gain kd=5 --gain width=0.3)
out=$("$lyap" "${lyap_args[@]}" 2>&1); rc=$?
if [ $rc -eq 1 ] && [[ "$out" == *"no certificate: law 'bounded_spring_pd' gives no error envelope"* &&
  "$out" == *"at the start"*"V = "* ]]; then ok; else bad "arm-lyapunov --plugin: exit $rc: $out"; fi
if "$lyap" "${lyap_args[@]}" --json | python3 -c '
import json, math, sys
d = json.load(sys.stdin)
v = d["lyapunov"]
e = 0.1 / math.sqrt(2)
want = 2 * 20 * 0.3**2 * math.log(math.cosh(e / 0.3))
assert d["law"] == "bounded_spring_pd" and not d["valid"] and d["envelope"] is None, d
assert v["certified"] and abs(v["value"] - want) <= 1e-9 * want, (v, want)
'; then ok; else bad "arm-lyapunov --plugin --json: V at the start is not the law's potential"; fi
refuses "arm-lyapunov: plugin law without the plugin" "unknown law 'bounded_spring_pd'" \
  "$lyap" planar_2link --law bounded_spring_pd
refuses "arm-lyapunov: missing file" \
  "arm-lyapunov: error: --plugin: plugin 'no/such/lib.so': no such file" \
  "$lyap" planar_2link --law pd_tracking --gain kp=1 --gain kd=1 --plugin no/such/lib.so
refuses "arm-lyapunov: wrong interface version" "plugin '$wrong' was built against plugin interface" \
  "$lyap" planar_2link --law pd_tracking --gain kp=1 --gain kd=1 --plugin "$wrong"

# arm-viewer: refused before it opens a bus or a port.
refuses "arm-viewer: missing file" "arm-viewer: error: --plugin: plugin 'no/such/lib.so': no such file" \
  "$viewer" --prefix planar_2link --port 0 --plugin no/such/lib.so
refuses "arm-viewer: wrong interface version" "plugin '$wrong' was built against plugin interface" \
  "$viewer" --prefix planar_2link --port 0 --plugin "$wrong"

echo "$passes passed, $failures failed"
[ "$failures" -eq 0 ]
