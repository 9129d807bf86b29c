#!/usr/bin/env bash
# arm-scenario report reads logs with armlog's checked reader: a huge data length in the middle
# of a log (liblcm's reader crashed on it with SIGSEGV), a log cut inside an event (liblcm's
# reader ended there silently) and a log whose first event is damaged each report the damage,
# naming the log, the byte offset and the reason, and fail "the log is undamaged" (exit 1); a
# directory is refused naming the path (exit 2, it was "(0 events)"); the undamaged log reports
# all its events without that check. The log is the fuzz corpus' short.lcmlog (one message of each type on
# prefix arm); the lengths are patched with python3.
#   usage: scenario_report_damaged_log_test.sh <source dir> <build dir>
set -u
src=${1:?usage: $0 <source dir> <build dir>}
build=${2:?usage: $0 <source dir> <build dir>}
report="$build/launch/sim/arm-scenario"
[ -x "$report" ] || { echo "FAIL: $report is not built"; exit 1; }
scenario="$src/launch/scenarios/pd_setpoint_pendulum.yaml"
log="$src/tests/fuzz/corpus/log_reader/short.lcmlog"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
passes=0 failures=0
ok() { passes=$((passes + 1)); echo "ok: $*"; }
bad() { failures=$((failures + 1)); echo "FAIL: $*"; }
# expect <exit status> <regex> <name> <log>
expect() {
  local want=$1 pattern=$2 name=$3 file=$4
  "$report" report "$scenario" "$file" --prefix arm >"$tmp/out" 2>&1
  local rc=$?
  if [ "$rc" -eq "$want" ] && grep -Eq -- "$pattern" "$tmp/out"; then ok "$name (exit $rc)"
  else bad "$name: exit $rc (expected $want), output:"; sed 's/^/  /' "$tmp/out"; fi
}
# patch <out> <python statements on bytearray d>: a copy of the log, changed
patch() {
  python3 - "$log" "$1" "$2" <<'PY'
import struct, sys
d = bytearray(open(sys.argv[1], "rb").read())
offsets, o = [], 0
while o + 28 <= len(d):  # event starts: magic, number, timestamp, channel length, data length
    offsets.append(o)
    _, _, _, cl, dl = struct.unpack(">IqqII", d[o:o + 28])
    o += 28 + cl + dl
exec(sys.argv[3])
open(sys.argv[2], "wb").write(d)
PY
}

# (its one state fails the scenario's expectations: exit 1 there too, from those)
# (the corpus log grows by one event with each new message type: count its events here)
events=$(python3 - "$log" <<'PY'
import struct, sys
d, o, n = open(sys.argv[1], "rb").read(), 0, 0
while o + 28 <= len(d):
    _, _, _, cl, dl = struct.unpack(">IqqII", d[o:o + 28])
    o += 28 + cl + dl
    n += 1
print(n)
PY
)
expect 1 "short.lcmlog \\($events events\\)" "the undamaged log reports every event ($events)" "$log"
grep -q "undamaged" "$tmp/out" && bad "an undamaged log got the damage check"
patch "$tmp/huge.lcm" 'struct.pack_into(">I", d, offsets[5] + 24, 0x7FFFFFF0)'
expect 1 "damaged log '$tmp/huge.lcm': at byte offset [0-9]+ \(event #5.*truncated" \
  "a huge data length in the log's middle is damage, not a crash" "$tmp/huge.lcm"
grep -q "expect FAIL: the log is undamaged" "$tmp/out" || bad "huge length: no failed damage check"
patch "$tmp/cut.lcm" 'del d[offsets[3] + 40:]'
expect 1 "damaged log '$tmp/cut.lcm': at byte offset [0-9]+ \(event #3.*truncated" \
  "a log cut inside an event says so" "$tmp/cut.lcm"
patch "$tmp/first.lcm" 'd[0] ^= 0xFF'
expect 1 "damaged log '$tmp/first.lcm': at byte offset 0 \(event #0.*bad magic" \
  "a log damaged at byte 0 says so" "$tmp/first.lcm"
mkdir "$tmp/dir.lcm"
expect 2 "cannot read log file '$tmp/dir.lcm': not a regular file" "a directory is refused" \
  "$tmp/dir.lcm"
echo "scenario report on damaged logs: $passes passed, $failures failed"
[ "$failures" -eq 0 ]
