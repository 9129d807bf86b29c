#!/usr/bin/env bash
# armlog's command line: exit statuses, one-line errors that name what and where, every
# subcommand on a recorded log (no network: the log is made in-process over memq://, and play
# publishes to memq://).
#   armlog_cli_test.sh <armlog> <armlog_make_log>
set -u
armlog="$1"; make_log="$2"
dir=$(mktemp -d); trap 'rm -rf "$dir"' EXIT
fails=0; passes=0
ok() { passes=$((passes + 1)); }
bad() { echo "FAIL: $*"; fails=$((fails + 1)); }
# expect <status> <text on stderr or stdout, "" for any> <command...>
expect() {
  local want="$1" text="$2"; shift 2
  "$@" >"$dir/out" 2>"$dir/err"; local got=$?
  if [ "$got" -ne "$want" ]; then bad "$* exited $got, expected $want"; cat "$dir/err"; return; fi
  if [ -n "$text" ] && ! grep -qF -- "$text" "$dir/out" "$dir/err"; then
    bad "$*: no '$text' in its output"; cat "$dir/out" "$dir/err"; return
  fi
  ok
}

"$make_log" "$dir/run" 1.0 >"$dir/made" || { echo "FAIL: could not make the log"; exit 1; }
log="$dir/run/run.lcm"
events=$(sed -n 's/^events=//p' "$dir/made")

expect 0 "arm1/ARM_STATE" "$armlog" info "$log"
expect 0 "" "$armlog" info "$log" --json
python3 -c "import json,sys; j=json.load(open('$dir/out')); sys.exit(0 if j['events']==$events else 1)" \
  && ok || bad "info --json: events != $events"

# bad input: exit 2, one line naming what and where
expect 2 "cannot open log file '$dir/nope.lcm'" "$armlog" info "$dir/nope.lcm"
expect 2 "--channel 'arm1/[' is not a valid regular expression" "$armlog" csv "$log" --channel 'arm1/['
expect 2 "unknown field 'nope' for arm_state_t (channel 'arm1/ARM_STATE')" \
  "$armlog" csv "$log" --channel arm1/ARM_STATE --fields q,nope
expect 2 "unknown robot" "$armlog" resim "$log" --robot r2d2
expect 2 "unknown law 'no_such_law'" "$armlog" replay-controller "$log" --robot planar_2link --law no_such_law
expect 2 "--gain 'kp' is not name=value" "$armlog" replay-controller "$log" --robot planar_2link --law pd_gravity --gain kp
expect 2 "" "$armlog"
expect 2 "" "$armlog" frobnicate "$log"
expect 2 "--speed must be a positive number" "$armlog" play "$log" --lcm-url memq:// --speed 0

# a cut log: read up to the last complete event, offset and event number reported, exit 3;
# --skip-damaged: exit 0
size=$(stat -c %s "$log")
head -c $((size / 2 + 13)) "$log" >"$dir/cut.lcm"
expect 3 "damaged log '$dir/cut.lcm': at byte offset" "$armlog" info "$dir/cut.lcm"
grep -q "(event #[0-9]*, counting complete events from 0): truncated" "$dir/err" && ok || bad "no event number"
expect 0 "skipped 1 damaged part" "$armlog" info "$dir/cut.lcm" --skip-damaged

# a log recorded before the last change of arm_state_t and arm_command_t (session_nonce,
# state_nonce): their earlier fingerprints are named as such, not as corruption; resim and
# replay-controller, which need those messages, stop with that line (exit 3)
python3 - "$log" "$dir/old.lcm" <<'PY'
import struct, sys
earlier = {b"ARM_STATE": bytes.fromhex("56c9c463d2f25865"), b"ARM_COMMAND": bytes.fromhex("9a2c70111e8c2e02")}
data, out, pos = open(sys.argv[1], "rb").read(), bytearray(), 0
while pos + 28 <= len(data):
    clen, dlen = struct.unpack_from(">II", data, pos + 20)
    channel = data[pos + 28:pos + 28 + clen]
    body = bytearray(data[pos + 28 + clen:pos + 28 + clen + dlen])
    fp = earlier.get(channel.rsplit(b"/", 1)[-1])
    if fp is not None:
        body[:8] = fp
    out += data[pos:pos + 28 + clen] + body
    pos += 28 + clen + dlen
open(sys.argv[2], "wb").write(out)
PY
expect 0 "an arm_state_t of an earlier version of messages/arm_state_t.lcm" "$armlog" info "$dir/old.lcm"
expect 3 "was recorded with earlier message versions" \
  "$armlog" resim "$dir/old.lcm" --robot planar_2link --scenario "$dir/run/scenario.yaml"
grep -qF "before session_nonce was added" "$dir/err" && ok || bad "resim does not say which version"
expect 3 "was recorded with earlier message versions" \
  "$armlog" replay-controller "$dir/old.lcm" --robot planar_2link --law pd_gravity
expect 3 "damaged log" "$armlog" resim "$dir/cut.lcm" --robot planar_2link --scenario "$dir/run/scenario.yaml"

# every subcommand on the whole log
expect 0 "reproduced bit for bit" "$armlog" resim "$log" --robot planar_2link --scenario "$dir/run/scenario.yaml"
expect 0 "bit-identical" "$armlog" replay-controller "$log" --robot planar_2link --law pd_gravity \
  --gain kp=20 --gain kp=10 --gain kd=3 --gain kd=0.5
expect 1 "first mismatch" "$armlog" replay-controller "$log" --robot planar_2link --law pd_gravity --gain kp=5
expect 0 "seq,q[0],q[1]" "$armlog" csv "$log" --channel arm1/ARM_STATE --fields seq,q
rows=$(wc -l <"$dir/out")
[ "$rows" -eq "$(sed -n 's/^states=//p' "$dir/made" | awk '{print $1 + 1}')" ] && ok || bad "csv rows $rows"
expect 0 "" "$armlog" csv "$log" --channel 'arm1/LYAPUNOV' -o "$dir/v.csv"
[ -s "$dir/v.csv" ] && ok || bad "csv -o wrote nothing"
expect 0 "joint_error.png" "$armlog" plot "$log" -o "$dir/plots"
for f in joint_error torques lyapunov; do
  for ext in png svg; do [ -s "$dir/plots/$f.$ext" ] && ok || bad "no $f.$ext"; done
done
expect 0 "messages published" "$armlog" play "$log" --lcm-url memq:// --speed 50 --channel 'arm1/ARM_STATE'
expect 0 "3 messages published" sh -c "printf nnn | '$armlog' play '$log' --lcm-url memq:// --paused"

echo "$passes passed, $fails failed"
[ "$fails" -eq 0 ]
