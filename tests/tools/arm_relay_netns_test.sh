#!/usr/bin/env bash
# arm-relay on a real bus: inside a private network namespace (only `lo`, ttl=0), the relay
# forwards between two udpm:// URLs on different ports (bus A 7701, bus B 7702), and relay_probe
# publishes N numbered 64-byte messages on one and counts what arrives. Checks:
#   - no rules: all N arrive on B, in order, none duplicated or corrupt; the relay counts N
#     received and N forwarded; LCM's own LCM_SELF_TEST is not forwarded;
#   - delay=0.01,jitter=0.005: no message arrives earlier than the delay; the median latency is
#     within 7.5 ms of 12.5 ms;
#   - loss=0.2 with --seed 11: the count is within the binomial 5-sigma bound of 0.8 N, and two
#     runs with the same seed deliver exactly the same message numbers (the decision for the
#     k-th message of a channel depends only on seed, channel and k); the relay's dropped count
#     is N minus what arrived; another seed delivers a different set;
#   - reorder=0.1,hold=0.005 at 2 kHz: messages are overtaken (the probe sees reordering) and none
#     is lost;
#   - --both-ways: the relay receives its own publications (udpm loops them back) and must not
#     forward them back: a probe publishing on A sees exactly N on A (its own) and N on B, both
#     ways round, with duplicate=0.2 too (each copy's echo suppressed); the relay counts the
#     echoes it suppressed;
#   - --progress prints progress lines; SIGINT ends it with exit 0 and the summary;
#   - between two namespaces on the same URL (--netns-a, --netns-b), both ways with loss=0.1:
#     the far namespace receives exactly what the relay forwarded, the near one only its own.
# Tolerances: bounds are exact where the relay's decisions are deterministic and loopback UDP at
# 2 kHz loses nothing (all counts and sets); the loss count gets the 5-sigma binomial bound.
# Wall clock (label wallclock): the delay checks are about time (no message earlier than its
# delay: exact; the median latency within 7.5 ms: scheduling slack); counts and sets are exact.
# The relay and the probes run under SCHED_FIFO (tests/support/realtime_priority.sh).
# Exit 77 (ctest SKIP_RETURN_CODE) when network namespaces are unavailable (not root, no `ip`,
# or `ip netns add` refused). The namespaces and the temporary files are always removed.
#   usage: arm_relay_netns_test.sh <arm-relay> <relay_probe>
set -u
relay=${1:?usage: $0 <arm-relay> <relay_probe>}
probe=${2:?usage: $0 <arm-relay> <relay_probe>}

skip() { echo "SKIP: $* (this test needs root and 'ip netns'; relay_fault_model_test covers the fault model)"; exit 77; }
# shellcheck source=../support/multicast_netns.sh
. "$(dirname "$0")/../support/multicast_netns.sh"
# The relay and the probes under SCHED_FIFO (node_prio): the counts are exact and the delays are
# measured, so a busy machine must not stall a receiver until its LCM queue overflows.
# shellcheck source=../support/realtime_priority.sh
. "$(dirname "$0")/../support/realtime_priority.sh"
require_netns_tools

ns="armrelay_test_$$_${RANDOM}"
ns2="${ns}_b"
relay_pid="" far_pid=""
tmp=$(mktemp -d)
stop_pid() {  # stop_pid <pid>: TERM, then KILL if it is still there
  [ -n "$1" ] || return 0
  if kill -0 "$1" 2>/dev/null; then
    kill -TERM "$1" 2>/dev/null
    sleep 0.2
    kill -KILL "$1" 2>/dev/null
  fi
  wait "$1" 2>/dev/null
}
cleanup() {
  stop_pid "$relay_pid"; stop_pid "$far_pid"
  ip netns del "$ns" 2>/dev/null
  ip netns del "$ns2" 2>/dev/null
  rm -rf "$tmp"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

make_multicast_netns "$ns" "$tmp"
url_a="udpm://239.255.76.67:7701?ttl=0"
url_b="udpm://239.255.76.67:7702?ttl=0"
n=2000

passes=0 failures=0
ok() { passes=$((passes + 1)); echo "ok: $*"; }
bad() { failures=$((failures + 1)); echo "FAIL: $*"; }
in_ns() { ip netns exec "$ns" "$@"; }

# start_relay <name> <relay options...>: runs arm-relay A -> B in the namespace and waits for its
# banner (printed after it has subscribed).
start_relay() {
  local name=$1; shift
  # (ip netns exec execs the relay: $! is the relay's pid, which the signals below must reach)
  ip netns exec "$ns" "${node_prio[@]}" "$relay" --from "$url_a" --to "$url_b" "$@" 2>"$tmp/$name.relay" &
  relay_pid=$!
  for _ in $(seq 50); do
    grep -q "^arm-relay: udpm" "$tmp/$name.relay" && return 0
    sleep 0.05
  done
  bad "$name: the relay did not start: $(cat "$tmp/$name.relay")"
}
# stop_relay <signal>: stops it and returns its exit status.
stop_relay() {
  kill "-$1" "$relay_pid"
  wait "$relay_pid"; local rc=$?
  relay_pid=""
  return $rc
}
# probe <name> <probe options...>: publishes n messages, output in $tmp/<name>.probe
probe() {
  local name=$1; shift
  in_ns "${node_prio[@]}" "$probe" --count "$n" --interval 0.0005 --quiet 0.5 --max-listen 10 --list "$tmp/$name.list" "$@" \
    >"$tmp/$name.probe" 2>&1 || bad "$name: the probe failed: $(cat "$tmp/$name.probe")"
}
# field <file> <listen index> <word>: the number after <word> on the probe's line for a listener
field() { awk -v k="listen $2:" -v w="$3" 'index($0, k) == 1 { for (i = 1; i < NF; i++) if ($i == w) print $(i + 1) }' "$1"; }
# counter <relay file> <direction> <counter words...>: from the relay's summary line of the
# probe's channel
counter() {
  local f=$1 dir=$2; shift 2
  grep "^arm-relay $dir RELAY_PROBE:" "$f" | sed -n "s/.*[:,] $*\ \([0-9]*\).*/\1/p"
}

# 1. No rules: everything arrives, in order.
start_relay plain
probe plain --publish "$url_a" --listen "$url_b"
stop_relay TERM; rc=$?
[ $rc -eq 0 ] && ok "plain: relay exit 0 on SIGTERM" || bad "plain: relay exit $rc"
line=$(head -1 "$tmp/plain.probe")
if [ "$(field "$tmp/plain.probe" 0 distinct)" = "$n" ] && [ "$(field "$tmp/plain.probe" 0 received)" = "$n" ] &&
   [ "$(field "$tmp/plain.probe" 0 reordered)" = 0 ] && [ "$(field "$tmp/plain.probe" 0 corrupt)" = 0 ]; then
  ok "plain: all $n arrive on B in order: $line"
else bad "plain: $line"; fi
[ "$(counter "$tmp/plain.relay" 'A->B' received)" = "$n" ] && [ "$(counter "$tmp/plain.relay" 'A->B' forwarded)" = "$n" ] &&
  ok "plain: the relay counts $n received and forwarded" || bad "plain: relay summary: $(cat "$tmp/plain.relay")"
grep -q "^arm-relay A->B RELAY_PROBE: received $n," "$tmp/plain.relay" && ok "plain: per-channel counters" ||
  bad "plain: no per-channel line"
grep -q "^arm-relay A->B total: received $n, forwarded $n," "$tmp/plain.relay" &&
  ! grep -q LCM_SELF_TEST "$tmp/plain.relay" && ok "plain: LCM's own LCM_SELF_TEST is not forwarded" ||
  bad "plain: the total is not the probe's channel: $(grep total "$tmp/plain.relay")"

echo "plain: latency through the relay [ms]: min $(field "$tmp/plain.probe" 0 min) median $(field "$tmp/plain.probe" 0 median) max $(field "$tmp/plain.probe" 0 max)"

# 1b. delay=0.01, jitter=0.005: no message is released early (the latency the probe measures,
# publication to handler, is never below the delay: exact), and the median is within 7.5 ms of
# the uniform jitter's median 12.5 ms (scheduling on a loaded 2-core machine adds milliseconds).
start_relay delay --rule 'RELAY_PROBE:delay=0.01,jitter=0.005'
probe delay --publish "$url_a" --listen "$url_b"
stop_relay TERM || bad "delay: relay exit status"
dmin=$(field "$tmp/delay.probe" 0 min) dmed=$(field "$tmp/delay.probe" 0 median) dmax=$(field "$tmp/delay.probe" 0 max)
[ "$(field "$tmp/delay.probe" 0 distinct)" = "$n" ] &&
  awk -v a="$dmin" -v m="$dmed" 'BEGIN { exit !(a >= 10.0 && m >= 10.0 && m <= 20.0) }' &&
  ok "delay: all $n arrive, latency [ms] min $dmin median $dmed max $dmax (delay 10, jitter 5)" ||
  bad "delay: $(cat "$tmp/delay.probe")"

# 2. loss=0.2, seed 11, twice; then seed 12.
lo=$(awk -v n=$n 'BEGIN { printf "%d", 0.8 * n - 5 * sqrt(n * 0.2 * 0.8) }')
hi=$(awk -v n=$n 'BEGIN { printf "%d", 0.8 * n + 5 * sqrt(n * 0.2 * 0.8) + 1 }')
for run in loss1 loss2 loss3; do
  seed=11; [ $run = loss3 ] && seed=12
  start_relay $run --rule 'RELAY_.*:loss=0.2' --seed $seed
  probe $run --publish "$url_a" --listen "$url_b"
  stop_relay TERM || bad "$run: relay exit status"
  got=$(field "$tmp/$run.probe" 0 received)
  dropped=$(counter "$tmp/$run.relay" 'A->B' dropped)
  if [ -n "$got" ] && [ "$got" -ge "$lo" ] && [ "$got" -le "$hi" ]; then
    ok "$run (seed $seed): $got of $n arrive, within [$lo, $hi]"
  else bad "$run: $got arrive, not within [$lo, $hi]: $(cat "$tmp/$run.probe")"; fi
  [ -n "$got" ] && [ "$dropped" = $((n - got)) ] && ok "$run: the relay dropped $dropped = $n - $got" ||
    bad "$run: relay dropped '$dropped', probe got '$got'"
done
cmp -s "$tmp/loss1.list" "$tmp/loss2.list" && ok "same seed: the same $(wc -l <"$tmp/loss1.list") message numbers arrive in both runs" ||
  bad "same seed, different deliveries: $(diff "$tmp/loss1.list" "$tmp/loss2.list" | head -5)"
cmp -s "$tmp/loss1.list" "$tmp/loss3.list" && bad "seeds 11 and 12 deliver the same set" || ok "another seed delivers another set"

# 3. Reordering: held-back messages are overtaken, none is lost.
start_relay reorder --rule 'RELAY_PROBE:reorder=0.1,hold=0.005'
probe reorder --publish "$url_a" --listen "$url_b"
stop_relay TERM || bad "reorder: relay exit status"
reord=$(field "$tmp/reorder.probe" 0 reordered)
[ "$(field "$tmp/reorder.probe" 0 distinct)" = "$n" ] && [ "$(field "$tmp/reorder.probe" 0 received)" = "$n" ] &&
  [ "${reord:-0}" -gt 0 ] && ok "reorder: all $n arrive, $reord overtaken (relay: $(counter "$tmp/reorder.relay" 'A->B' reordered))" ||
  bad "reorder: $(cat "$tmp/reorder.probe")"

# 4. Both ways: no echo loop, from either side, with and without duplication.
for rules in none dup; do
  opts=(--both-ways --progress 0.2)
  [ $rules = dup ] && opts+=(--rule 'RELAY_PROBE:duplicate=0.2' --seed 5)
  for from in a b; do
    name="both_${rules}_$from"
    if [ $from = a ]; then pub=$url_a; other=$url_b; dir='A->B'; else pub=$url_b; other=$url_a; dir='B->A'; fi
    start_relay "$name" "${opts[@]}"
    probe "$name" --publish "$pub" --listen "$pub" --listen "$other"
    sleep 0.3  # a loop, if there were one, would keep the relay busy; give it time to show
    stop_relay INT; rc=$?
    own=$(field "$tmp/$name.probe" 0 received)
    far=$(field "$tmp/$name.probe" 1 received)
    far_distinct=$(field "$tmp/$name.probe" 1 distinct)
    fwd=$(counter "$tmp/$name.relay" "$dir" forwarded)
    echoes=$(counter "$tmp/$name.relay" "$dir" echoes suppressed)
    dups=$(counter "$tmp/$name.relay" "$dir" duplicated)
    [ "$own" = "$n" ] && ok "$name: $own on the publishing bus (its own only, nothing came back)" ||
      bad "$name: $own on the publishing bus, expected $n: $(cat "$tmp/$name.probe")"
    [ "$far_distinct" = "$n" ] && [ "$far" = "$fwd" ] && [ "$echoes" = "$fwd" ] &&
      ok "$name: $far on the other bus = $fwd forwarded = $echoes echoes suppressed ($dups duplicated)" ||
      bad "$name: far $far (distinct $far_distinct), forwarded $fwd, echoes $echoes: $(cat "$tmp/$name.relay")"
    if [ $rules = dup ]; then
      [ "$far" = $((n + dups)) ] && [ "${dups:-0}" -gt 0 ] && ok "$name: duplicates arrive: $far = $n + $dups" ||
        bad "$name: $far arrive with $dups duplicated"
    fi
    [ $rc -eq 0 ] && grep -q "(stopped by signal)" "$tmp/$name.relay" && ok "$name: SIGINT: exit 0 with the summary" ||
      bad "$name: SIGINT: exit $rc"
    grep -q "^arm-relay: [0-9.]* s: received" "$tmp/$name.relay" && ok "$name: progress lines" || bad "$name: no progress line"
  done
done

# 5. Between two namespaces on the same URL (--netns-a, --netns-b: each bus opened inside its
# namespace), both ways, loss=0.1: a listener in the second namespace gets what the relay
# forwarded, the publisher in the first sees only its own messages.
make_multicast_netns "$ns2" "$tmp"
url="$lcm_netns_url"
"${node_prio[@]}" "$relay" --from "$url" --to "$url" --netns-a "$ns" --netns-b "$ns2" --both-ways \
  --rule 'RELAY_PROBE:loss=0.1' --seed 3 2>"$tmp/two.relay" &
relay_pid=$!
for _ in $(seq 50); do grep -q "^arm-relay: udpm" "$tmp/two.relay" && break; sleep 0.05; done
ip netns exec "$ns2" "${node_prio[@]}" "$probe" --publish "$url" --listen "$url" --count 0 --quiet 1 --max-listen 10 \
  >"$tmp/two_far.probe" 2>&1 &
far_pid=$!
sleep 0.3  # the listener subscribes before the publisher starts
probe two --publish "$url" --listen "$url"
wait "$far_pid"; far_pid=""
stop_relay TERM || bad "two namespaces: relay exit status"
own=$(field "$tmp/two.probe" 0 received)
far=$(field "$tmp/two_far.probe" 0 received)
fwd=$(counter "$tmp/two.relay" 'A->B' forwarded)
dropped=$(counter "$tmp/two.relay" 'A->B' dropped)
[ "$own" = "$n" ] && [ -n "$far" ] && [ "$far" = "$fwd" ] && [ "$far" = $((n - dropped)) ] && [ "$far" -lt "$n" ] &&
  ok "two namespaces, one URL: $far of $n forwarded from $ns to $ns2 ($dropped dropped), $own seen at home" ||
  bad "two namespaces: own $own, far $far, forwarded $fwd, dropped $dropped: $(cat "$tmp/two.relay" "$tmp/two_far.probe")"

ip netns del "$ns" 2>/dev/null
ip netns del "$ns2" 2>/dev/null
ip netns list | awk '{print $1}' | grep -qx "$ns" && bad "namespace $ns left behind" || ok "namespace removed"
ip netns list | awk '{print $1}' | grep -qx "$ns2" && bad "namespace $ns2 left behind" || ok "second namespace removed"
echo "$passes passed, $failures failed"
[ $failures -eq 0 ]
