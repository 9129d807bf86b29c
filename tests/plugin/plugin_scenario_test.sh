#!/usr/bin/env bash
# A scenario's controller.plugins: arm-sim (plant and controller in one process over memq://,
# lockstep) runs pd_gravity on the 2-link arm and, at t = 0.4 s while the arm moves, the
# scenario's select event swaps to the plugin's bounded_spring_pd; arm-scenario report then
# checks the run from its log: the swap at 0.4 s to that law, no certificate violation, the
# final error below 1e-3 rad (3.6 s at decay rates of ~4/s and ~14/s near the set point leave
# ~1e-6 rad of a 1 rad start), no refusal. A relative plugin path is taken from the scenario's
# folder; a missing plugin or one of another interface version is refused by arm-scenario check
# naming the key and the file (exit 2). armlog replay-controller --plugin re-runs the plugin's
# law on the logged states and must give the logged commands bit for bit (tolerance 0: the
# same law code on the same states in lockstep; the commands before the swap are another law's
# and are not compared), and refuses a missing plugin naming --plugin (exit 2). The launcher
# gives the viewer it starts the scenario's plugins (arm-scenario check --json, --plugin).
#   usage: plugin_scenario_test.sh <arm-sim> <arm-scenario> <good plugin> <wrong-version plugin>
#          <armlog>
set -u
sim="$1" scen="$2" good="$3" wrong="$4" armlog="$5"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
passes=0 failures=0
ok() { passes=$((passes + 1)); echo "ok: $*"; }
bad() { failures=$((failures + 1)); echo "FAIL: $*"; }

cp "$good" "$tmp/libbounded_spring_pd.so"
scenario() {  # scenario <file> <plugin entry>
  cat >"$1" <<YAML
name: plugin_swap_2link
description: "planar 2-link: pd_gravity, then a plugin's bounded_spring_pd from t = 0.4 s"
cites: "Koditschek (1987), Theorem 3 (eq. 20), then sec. 4.2.2 with a log cosh potential"
robot: planar_2link
clock: lockstep
duration: 4.0
plant:
  motors: false
  friction: false
controller:
  plugins: [$2]
  law: pd_gravity
  gains: {kp: [20, 10], kd: [3, 0.5]}
  set_point: [1.0, -0.5]
events:
  - at: 0.4
    select:
      law: bounded_spring_pd
      gains: {kp: [20, 10], kd: [3, 0.5], width: 0.5}
expect:
  final_error_below: 1.0e-3
  swaps: [{at: 0.4, law: bounded_spring_pd}]
  max_refusals: 0
  certificate: {violations_max: 0}
YAML
}
scenario "$tmp/plugin_swap.yaml" libbounded_spring_pd.so   # relative: from the scenario's folder
mkdir -p "$tmp/elsewhere"  # the working directory is not the scenario's folder
if (cd "$tmp/elsewhere" && "$sim" "$tmp/plugin_swap.yaml" --log "$tmp/run.lcm" --quiet >"$tmp/sim.log" 2>&1); then
  ok "arm-sim ran the scenario with its plugin"
else
  bad "arm-sim: $(tail -8 "$tmp/sim.log")"
fi
if "$scen" report "$tmp/plugin_swap.yaml" "$tmp/run.lcm" >"$tmp/report.log" 2>&1; then
  ok "arm-scenario report: every expectation held ($(grep -i swap "$tmp/report.log" | head -1))"
else
  bad "arm-scenario report: $(cat "$tmp/report.log")"
fi

replay=("$armlog" replay-controller "$tmp/run.lcm" --robot planar_2link --law bounded_spring_pd
        --gain 'kp[0]=20' --gain 'kp[1]=10' --gain 'kd[0]=3' --gain 'kd[1]=0.5' --gain width=0.5 --set-point 1.0,-0.5)
out=$("${replay[@]}" --plugin "$tmp/libbounded_spring_pd.so" 2>&1); rc=$?
if [ $rc -eq 0 ] && [[ "$out" =~ ([0-9]+)\ commands\ compared,\ ([0-9]+)\ bit-identical ]] &&
  [ "${BASH_REMATCH[1]}" -gt 3000 ] && [ "${BASH_REMATCH[1]}" = "${BASH_REMATCH[2]}" ]; then
  ok "armlog replay-controller --plugin: ${BASH_REMATCH[1]} of the plugin law's commands bit-identical"
else
  bad "armlog replay-controller --plugin: exit $rc: $out"
fi
out=$("${replay[@]}" --plugin "$tmp/no_such_lib.so" 2>&1); rc=$?
if [ $rc -eq 2 ] && [[ "$out" == *"--plugin"*"no_such_lib.so"* ]]; then
  ok "armlog replay-controller refuses a missing plugin naming --plugin"
else
  bad "armlog replay-controller, missing plugin: exit $rc: $out"
fi

# The launcher passes the scenario's plugins on to the arm-viewer it starts: arm-scenario check
# --json lists them as absolute files (resolved from the scenario's folder, whatever the working
# directory), and arm_launch's viewer_plugins turns them into --plugin options.
launch_dir="$(cd "$(dirname "$0")/../../launch" && pwd)"
out=$(cd "$tmp/elsewhere" && "$scen" check "$tmp/plugin_swap.yaml" --json 2>&1 |
  PYTHONPATH="$launch_dir" python3 -c '
import json, sys
from arm_launch.netns_mode import viewer_plugins
print(" ".join(viewer_plugins(json.loads(sys.stdin.read()))))'); rc=$?
if [ $rc -eq 0 ] && [ "$out" = "--plugin $tmp/libbounded_spring_pd.so" ]; then
  ok "the launcher's viewer gets the scenario's plugin: $out"
else
  bad "arm-scenario check --json / viewer_plugins: exit $rc: $out"
fi

refused() {  # refused <description> <expected text> <plugin entry>
  scenario "$tmp/bad.yaml" "$3"
  local out rc
  out=$("$scen" check "$tmp/bad.yaml" 2>&1); rc=$?
  if [ $rc -eq 2 ] && [[ "$out" == *"plugins"* && "$out" == *"$2"* ]]; then ok "$1 refused"; else
    bad "$1: exit $rc: $out"; fi
}
refused "a missing plugin" "no/such/lib.so': no such file" no/such/lib.so
refused "a plugin of another interface version" "interface version 2" "$wrong"

echo "$passes passed, $failures failed"
[ "$failures" -eq 0 ]
