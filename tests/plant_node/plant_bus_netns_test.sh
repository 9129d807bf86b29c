#!/usr/bin/env bash
# arm-plant on a real bus: udpm:// multicast inside a private network namespace, so the test
# neither sees nor sends traffic outside its own loopback (the namespace has only `lo`, and the
# URL has ttl=0). Runs the plant and plant_bus_client in the namespace twice:
#   lockstep: states arrive in order, commands are answered and applied, an unanswered state is
#             re-sent unchanged, a NaN command is refused on REFUSAL and counted;
#   realtime: states arrive at the step rate, and when the client stops answering the watchdog
#             fallback flag appears within the timeout of the last command, on the plant's clock.
# Wall clock (label wallclock): the lockstep part is exact; the realtime part is about the
# watchdog, so its latency is strict on the plant's clock: the flag within the timeout, plus
# twice the longest interval between two states in between (the tick that trips and the state
# that shows it; a plant that is not scheduled cannot step, so a stall on a busy machine is
# allowed for). The client's scheduling
# does not enter, and an earlier trip while the client still answers is not checked.
# Then SIGTERM must end the plant with exit 0 and its one-line summary on stderr.
# Exit 77 (ctest SKIP_RETURN_CODE) only when network namespaces are unavailable (not root, no
# `ip`, or the kernel/container refuses `ip netns add`). The namespace is always deleted.
#   usage: plant_bus_netns_test.sh <arm-plant> <plant_bus_client>
set -u
plant=${1:?usage: $0 <arm-plant> <plant_bus_client>}
client=${2:?usage: $0 <arm-plant> <plant_bus_client>}

skip() { echo "SKIP: $* (the bus test needs root and 'ip netns'; the memq tests cover the node in-process)"; exit 77; }
# shellcheck source=../support/multicast_netns.sh
. "$(dirname "$0")/../support/multicast_netns.sh"
require_netns_tools

ns="armplant_test_$$_${RANDOM}"
plant_pid=""
tmp=$(mktemp -d)
cleanup() {
  if [ -n "$plant_pid" ] && kill -0 "$plant_pid" 2>/dev/null; then
    kill -TERM "$plant_pid" 2>/dev/null
    sleep 0.2
    kill -KILL "$plant_pid" 2>/dev/null
  fi
  ip netns del "$ns" 2>/dev/null
  rm -rf "$tmp"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

make_multicast_netns "$ns" "$tmp"
url="$lcm_netns_url"
fail=0

start_plant() {  # args: extra arm-plant options
  ip netns exec "$ns" "$plant" --robot planar_2link --lcm-url "$url" --prefix bus1 "$@" \
    2>"$tmp/plant.err" &
  plant_pid=$!
}

stop_plant() {  # SIGTERM; expects exit 0 and a summary line
  kill -TERM "$plant_pid"
  wait "$plant_pid"
  local rc=$?
  plant_pid=""
  if [ "$rc" -ne 0 ]; then
    echo "FAIL: arm-plant exited $rc after SIGTERM"; cat "$tmp/plant.err"; fail=1
  fi
  if ! grep -q "steps (.* s sim).*commands applied .* refused .*watchdog trips" "$tmp/plant.err"; then
    echo "FAIL: no summary line on arm-plant's stderr"; cat "$tmp/plant.err"; fail=1
  else
    echo "plant: $(tail -n 1 "$tmp/plant.err")"
  fi
}

echo "== lockstep over $url in namespace $ns"
start_plant --clock lockstep --resend-interval 0.05 --sender-id 555
ip netns exec "$ns" "$client" --lcm-url "$url" --prefix bus1 --clock lockstep --states 300 --timeout 30 || fail=1
stop_plant

echo "== realtime"
start_plant --clock realtime --watchdog-timeout 0.1 --rate 500
ip netns exec "$ns" "$client" --lcm-url "$url" --prefix bus1 --clock realtime --command-time 0.5 --watchdog 0.1 \
  --timeout 30 || fail=1
stop_plant
grep -q "watchdog: no command accepted" "$tmp/plant.err" || { echo "FAIL: the plant did not report the watchdog trip"; fail=1; }

[ "$fail" -eq 0 ] && echo "PASS" || echo "FAILED"
exit "$fail"
