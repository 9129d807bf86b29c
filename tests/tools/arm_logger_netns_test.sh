#!/usr/bin/env bash
# arm-logger on a real bus: inside a private network namespace (only `lo`, ttl=0), relay_probe
# publishes a burst of numbered messages as fast as it can, and arm-logger records them. Checks:
#   - a burst of 5000 messages of 200 bytes (the size of a 7-joint ARM_STATE): the log holds all
#     5000, in order, each byte for byte; SIGINT ends arm-logger with exit 0 and its summary
#     counts 5000 events. Exact: loopback delivers every datagram to the socket (8 MiB buffer,
#     1 MB burst) and the logger's queue holds them all. The control: a second arm-logger with
#     --queue-capacity 30 (LCM's default, and lcm-logger's) on the same burst keeps fewer;
#   - the channel regex: a second channel published alongside is not recorded;
#   - an existing file is refused without -f (exit 2, the file unchanged), a bad regex and a
#     bad URL are refused with errors naming them (exit 2, 3).
# Wall clock (label wallclock): a burst on a real bus; nothing is timed, the counts are exact.
# Exit 77 (ctest SKIP_RETURN_CODE) when network namespaces are unavailable (not root, no `ip`,
# or `ip netns add` refused). The namespace and the temporary files are always removed.
#   usage: arm_logger_netns_test.sh <arm-logger> <relay_probe>
set -u
logger=${1:?usage: $0 <arm-logger> <relay_probe>}
probe=${2:?usage: $0 <arm-logger> <relay_probe>}

skip() { echo "SKIP: $* (this test needs root and 'ip netns'; bus_log_test covers the logger in-process)"; exit 77; }
# shellcheck source=../support/multicast_netns.sh
. "$(dirname "$0")/../support/multicast_netns.sh"
require_netns_tools

ns="armlogger_test_$$_${RANDOM}"
log_pid="" q30_pid=""
tmp=$(mktemp -d)
cleanup() {
  for p in $log_pid $q30_pid; do kill -KILL "$p" 2>/dev/null; wait "$p" 2>/dev/null; done
  ip netns del "$ns" 2>/dev/null
  rm -rf "$tmp"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

make_multicast_netns "$ns" "$tmp"
url="udpm://239.255.76.67:7703?ttl=0"
n=5000 size=200

passes=0 failures=0
ok() { passes=$((passes + 1)); echo "ok: $*"; }
bad() { failures=$((failures + 1)); echo "FAIL: $*"; }

# check_log <file> <n> <size> <channel>: every event of the log is on <channel>, numbered 0..n-1
# in order, with relay_probe's payload (number, time, then (number + k) & 0xff).
check_log() {
  python3 - "$@" <<'PY'
import struct, sys
path, n, size, channel = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), sys.argv[4]
data = open(path, "rb").read()
off, nums, bad = 0, [], []
while off + 28 <= len(data):
    magic, eventnum, _t, clen, dlen = struct.unpack(">IqqII", data[off:off + 28])
    if magic != 0xEDA1DA01:
        bad.append("bad magic at byte %d" % off); break
    ch = data[off + 28:off + 28 + clen].decode()
    body = data[off + 28 + clen:off + 28 + clen + dlen]
    off += 28 + clen + dlen
    if ch != channel:
        bad.append("event %d on channel %s" % (eventnum, ch)); continue
    k = struct.unpack(">I", body[:4])[0]
    if len(body) != size or any(body[j] != (k + j) & 0xFF for j in range(12, size)):
        bad.append("message %d corrupt" % k)
    nums.append(k)
if off != len(data):
    bad.append("%d trailing bytes" % (len(data) - off))
if nums != list(range(n)):
    missing = sorted(set(range(n)) - set(nums))
    bad.append("%d of %d messages logged (%d missing, first %s), in order: %s"
               % (len(nums), n, len(missing), missing[:5], nums == sorted(nums)))
print("; ".join(bad) if bad else "%d messages in order, byte for byte" % len(nums))
sys.exit(1 if bad else 0)
PY
}

# The burst, with a second channel published alongside that the regex leaves out.
ip netns exec "$ns" "$logger" --lcm-url "$url" --channel 'PROBE' "$tmp/burst.lcm" 2>"$tmp/logger.err" &
log_pid=$!
for _ in $(seq 100); do grep -q "^arm-logger: recording" "$tmp/logger.err" && break; sleep 0.05; done
grep -q "^arm-logger: recording 'PROBE'" "$tmp/logger.err" && ok "banner after subscribing" ||
  bad "no banner: $(cat "$tmp/logger.err")"
# The control: a second arm-logger with LCM's default queue of 30 on the same burst must lose
# messages (lcm-logger, which has that queue, kept 268 to 549 of 5000 here), or the burst does
# not test the queue.
ip netns exec "$ns" "$logger" --lcm-url "$url" --channel 'PROBE' --queue-capacity 30 "$tmp/q30.lcm" \
  2>"$tmp/q30.err" &
q30_pid=$!
for _ in $(seq 100); do grep -q "^arm-logger: recording" "$tmp/q30.err" && break; sleep 0.05; done
ip netns exec "$ns" "$probe" --publish "$url" --listen "$url" --channel OTHER --count 300 --interval 0 \
  --quiet 0.2 >/dev/null 2>&1 &
other_pid=$!
ip netns exec "$ns" "$probe" --publish "$url" --listen "$url" --channel PROBE --count $n --interval 0 \
  --size $size --quiet 0.5 >"$tmp/probe.out" 2>&1 || bad "relay_probe failed: $(cat "$tmp/probe.out")"
wait "$other_pid"
kill -INT "$log_pid"; wait "$log_pid"; rc=$?; log_pid=""
[ $rc -eq 0 ] && ok "SIGINT: exit 0" || bad "SIGINT: exit $rc: $(cat "$tmp/logger.err")"
grep -q "^arm-logger: wrote $n events ($((n * size)) bytes) to $tmp/burst.lcm" "$tmp/logger.err" &&
  ok "summary: $(tail -n 1 "$tmp/logger.err")" || bad "summary: $(tail -n 2 "$tmp/logger.err")"
if out=$(check_log "$tmp/burst.lcm" $n $size PROBE); then ok "burst of $n: $out"; else bad "burst of $n: $out"; fi
kill -INT "$q30_pid"; wait "$q30_pid"; q30_pid=""
q30=$(sed -n 's/^arm-logger: wrote \([0-9]*\) events.*/\1/p' "$tmp/q30.err")
[ -n "$q30" ] && [ "$q30" -lt $n ] && ok "control: with a queue of 30 the same burst kept $q30 of $n" ||
  bad "control: with a queue of 30 the logger kept ${q30:-?} of $n: the burst does not test the queue"

# Refusals, each naming what is wrong.
echo "recorded before" >"$tmp/exists.lcm"
ip netns exec "$ns" "$logger" --lcm-url "$url" "$tmp/exists.lcm" 2>"$tmp/exists.err"; rc=$?
[ $rc -eq 2 ] && grep -q "exists; give another file or overwrite it with -f" "$tmp/exists.err" &&
  [ "$(cat "$tmp/exists.lcm")" = "recorded before" ] && ok "existing file refused, unchanged" ||
  bad "existing file: exit $rc: $(cat "$tmp/exists.err")"
"$logger" --channel '(' "$tmp/regex.lcm" 2>"$tmp/regex.err"; rc=$?
[ $rc -eq 2 ] && grep -q "\-\-channel '(': not a valid regex" "$tmp/regex.err" && [ ! -e "$tmp/regex.lcm" ] &&
  ok "bad regex refused" || bad "bad regex: exit $rc: $(cat "$tmp/regex.err")"
"$logger" --lcm-url 'nosuch://x' "$tmp/url.lcm" 2>"$tmp/url.err"; rc=$?
[ $rc -eq 3 ] && grep -q "cannot open LCM URL 'nosuch://x'" "$tmp/url.err" && ok "bad URL refused" ||
  bad "bad URL: exit $rc: $(cat "$tmp/url.err")"

echo "arm_logger_netns_test: $passes passed, $failures failed"
[ $failures -eq 0 ]
