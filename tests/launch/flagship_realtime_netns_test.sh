#!/usr/bin/env bash
# The flagship with --clock realtime as separate processes over udpm:// in a network namespace
# (arm-plant, arm-controller, arm-planner, arm-logger): the scenario's events fire at their
# scenario time, not at the first state, and every expectation is met (the checks of
# flagship_realtime_checks.sh); the namespace is removed. Exit 77 (skip) without root or ip.
# Runs the flagship's 6 s at wall speed.
#   usage: flagship_realtime_netns_test.sh <source dir> <build dir>
. "$(dirname "$0")/launch_test_lib.sh" "$@" "armrt_t$$"
. "$(dirname "$0")/flagship_realtime_checks.sh"
ns="${base}_1"

flagship_realtime_copy "$src" "$tmp/flagship.yaml"
"$launcher" --build-dir "$build" --netns-name "$ns" --clock realtime --progress 0 \
  --log "$tmp/run.lcm" "$tmp/flagship.yaml" >"$tmp/out" 2>"$tmp/err"
check_flagship_realtime $? "$tmp/out" "$tmp/err" "$build" "$src" "$tmp/run.lcm" "$tmp/flagship.yaml"
ns_gone "$ns" && ok "namespace $ns removed" || bad "namespace $ns left behind"

echo "$passes passed, $failures failed"
[ "$failures" -eq 0 ]
