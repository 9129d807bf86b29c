#!/usr/bin/env bash
# arm-lyapunov: constants and envelope in text and JSON, the simulation against the envelope, the
# exit codes (0 certified, 1 no certificate with the reason, 2 bad input with one line); a law
# without arm-lyapunov's own bounds is judged by the envelope it gives (none: exit 1).
#   usage: arm_lyapunov_cli_test.sh <arm-lyapunov>
set -u
tool=${1:?usage: $0 <arm-lyapunov>}
passes=0 failures=0
ok() { passes=$((passes + 1)); }
bad() { failures=$((failures + 1)); echo "FAIL: $*"; }
expect() {  # expect <exit code> <text the output must hold> <args...>
  local code=$1 text=$2 out rc; shift 2
  out=$("$tool" "$@" 2>&1); rc=$?
  if [ $rc -eq "$code" ] && [[ "$out" == *"$text"* ]]; then ok; else
    bad "arm-lyapunov $*: exit $rc (expected $code), output: $out"; fi
}
# 1-DOF PD of sec. 2.2.2: eq. 8's constants and Theorem 2's envelope.
expect 0 "envelope |e(t)| <= exp(" pendulum_1dof --law pd_setpoint --gain kp=9.16e-4 --gain kd=6.7e-4 --delta0 0.05 --e0 1
# Theorem 4 on the 2-link with a slow reference, simulated: inside the envelope.
expect 0 "(inside)" planar_2link --law pd_tracking --gain kp=0.0736 --gain kd=0.0532 \
  --amplitude 0.001 --rate 0.2 --e0 0.028 --domain 1 --simulate 5 --samples 300
# A faster reference: the envelope leaves the domain, so no certificate, exit 1, with the reason.
expect 1 "no certificate: the envelope's peak" planar_2link --law pd_tracking --gain kp=0.0736 \
  --gain kd=0.0532 --amplitude 0.1 --rate 1 --samples 300
# JSON: parses, and carries the constants.
if "$tool" pendulum_1dof --law pd_setpoint --gain kp=9.16e-4 --gain kd=6.7e-4 --delta0 0.05 --json |
    python3 -c 'import json,sys; d=json.load(sys.stdin); assert d["valid"] and len(d["alpha"]) == 4 and d["envelope"]["ultimate"] > 0'; then
  ok; else bad "JSON output does not parse or lacks the constants"; fi
# Another law is judged by its own certificate: pd_gravity gives no envelope, so exit 1 naming that.
expect 1 "no certificate: law 'pd_gravity' gives no error envelope" panda --law pd_gravity --gain kp=1 --gain kd=1
# Bad input: one line, exit 2.
expect 2 "arm-lyapunov: error: --law: unknown law 'no_such_law'; known laws: " panda --law no_such_law
expect 2 "give --gain kd=" pendulum_1dof --law pd_setpoint --gain kp=1
expect 2 "arm-lyapunov: error:" no_such_robot --law pd_setpoint --gain kp=1 --gain kd=1
expect 2 "1-DOF" panda --law pd_setpoint --gain kp=1 --gain kd=1
echo "$passes passed, $failures failed"
[ $failures -eq 0 ]
