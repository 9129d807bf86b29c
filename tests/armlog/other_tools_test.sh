#!/usr/bin/env bash
# other_tools_test.sh python|mcap ARMLOG MAKE_LOG PYTHON_TYPES SCHEMA_JSON NODE_MODULES [NODE]
# Makes the two logs (a recorded lockstep run of 2 s of sim time, and every_type_log.py's log of
# every message type) in a temporary directory, then runs the Python or the MCAP comparison with
# armlog csv on both (tests/python/arm_logs_matches_csv_test.py, mcap_readback_test.mjs).
set -euo pipefail
case_=$1 armlog=$2 make_log=$3 types=$4 schema=$5 modules=$6 node=${7:-}
here=$(cd "$(dirname "$0")" && pwd)
# Debian's interpreter, where python3-numpy installs (another python3 first on PATH may lack it;
# arm_logs then gives lists, and the comparison still runs).
py=/usr/bin/python3
[ -x "$py" ] || py=python3
tmp=$(mktemp -d "${TMPDIR:-/tmp}/armlog_other_tools.XXXXXX")
trap 'rm -rf "$tmp"' EXIT
mkdir -p "$tmp/run"
"$make_log" "$tmp/run" 2 >/dev/null
"$py" "$here/every_type_log.py" "$tmp/every_type.lcm" "$schema" "$types" >/dev/null
case "$case_" in
  python)
    "$py" "$here/../python/arm_logs_matches_csv_test.py" --armlog "$armlog" --python-types "$types" \
      "$tmp/run/run.lcm" "$tmp/every_type.lcm" ;;
  mcap)
    if [ -z "$node" ]; then echo "skip: node is not installed"; exit 77; fi
    "$node" "$here/mcap_readback_test.mjs" --armlog "$armlog" --modules "$modules" \
      "$tmp/run/run.lcm" "$tmp/every_type.lcm" ;;
  *) echo "unknown case '$case_'" >&2; exit 2 ;;
esac
