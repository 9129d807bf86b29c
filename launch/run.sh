#!/usr/bin/env bash
# The main job: set up, build, then run the flagship scenario with the launcher: the Panda under
# PD + gravity (Theorem 3), hot-swapped to computed torque (eq. 32) at t = 2 s, a new set point at
# t = 4 s, logged, with a summary checked against the scenario's expected outcome.
# Arguments go to the launcher (e.g. launch/run.sh launch/scenarios/pd_gravity_puma.yaml --memq).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
"$root/tools/build.sh" >/dev/null
exec "$root/launch/arm-launch" --build-dir "$root/build" "$@"
