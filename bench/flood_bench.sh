#!/usr/bin/env bash
# How much garbage the controller absorbs before it loses a genuine state: arm-plant (realtime,
# 1 kHz) and arm-controller in a network namespace this script makes and always deletes
# (tests/support/multicast_netns.sh; only lo, ttl=0), and a flooder (tests/safety/safety_forge
# --garbage) publishing random payloads as valid LCM datagrams on <prefix>/ARM_STATE at each rate
# for --seconds. Per rate:
#   sent      garbage datagrams the flooder published
#   counted   refused by the controller (REASON_DECODE_FAILED, its summary's "inputs refused"):
#             garbage its handler saw; each one also makes it publish a refusal_t, which its own
#             socket receives back (multicast loopback)
#   uncounted sent - counted: dropped before the handler, by the kernel or inside LCM
#   kernel    datagrams of every kind (garbage, states, the node's own echoes) the kernel dropped
#             at the controller's socket because its receive buffer was full (/proc/net/udp
#             "drops"); the rest of the uncounted garbage was dropped inside LCM (its receive
#             thread discards a message when the subscription's queue, --queue-capacity, is full)
#   states, missed  the controller's cycles and the gaps it counted in the genuine state seq
#   usage: bench/flood_bench.sh [--build DIR] [--rates "1000 10000 ..."] [--seconds S] [--bytes N]
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build="$root/build" rates="0 1000 3000 10000 30000 100000" seconds=2 bytes=100
while [ $# -gt 0 ]; do
  case "$1" in
    --build) build="$2"; shift 2 ;;
    --rates) rates="$2"; shift 2 ;;
    --seconds) seconds="$2"; shift 2 ;;
    --bytes) bytes="$2"; shift 2 ;;
    *) echo "flood_bench.sh: unknown option $1" >&2; exit 2 ;;
  esac
done
skip() { echo "flood_bench.sh: $*" >&2; exit 77; }
# shellcheck source=../tests/support/multicast_netns.sh
. "$root/tests/support/multicast_netns.sh"
require_netns_tools
plant="$build/plant/node/arm-plant" ctl="$build/controller/node/arm-controller"
forge="$build/tests/safety/safety_forge"
for b in "$plant" "$ctl" "$forge"; do [ -x "$b" ] || { echo "not built: $b" >&2; exit 2; }; done
scenario="$root/tests/safety/safety_2link.yaml" prefix=planar_2link
ns="armflood_$$" tmp=$(mktemp -d) pids=()
cleanup() {
  for p in "${pids[@]}"; do kill -TERM "$p" 2>/dev/null || true; done
  sleep 0.2
  for p in "${pids[@]}"; do kill -KILL "$p" 2>/dev/null || true; done
  ip netns del "$ns" 2>/dev/null || true
  rm -rf "$tmp"
}
trap cleanup EXIT
make_multicast_netns "$ns" "$tmp"
url="$lcm_netns_url"

# socket_drops <pid>: the kernel's drop counter of the UDP sockets of <pid> (in the namespace)
socket_drops() {
  local pid=$1 inodes
  inodes=$(ls -l "/proc/$pid/fd" 2>/dev/null | sed -n 's/.*socket:\[\([0-9]*\)\].*/\1/p' | tr '\n' '|')
  [ -n "$inodes" ] || { echo 0; return; }
  ip netns exec "$ns" cat /proc/net/udp |
    awk -v re="^(${inodes%|})$" 'NR > 1 && $10 ~ re { d += $13 } END { print d + 0 }'
}

printf '%-8s %-8s %-8s %-10s %-8s %-8s %-8s\n' rate/s sent counted uncounted kernel states missed
for rate in $rates; do
  dur=$(awk -v s="$seconds" 'BEGIN { print s + 1.5 }')
  ip netns exec "$ns" "$plant" --scenario "$scenario" --lcm-url "$url" --duration "$dur" --quiet \
    2>"$tmp/plant.err" &
  pp=$!; pids+=("$pp")
  ip netns exec "$ns" "$ctl" --scenario "$scenario" --lcm-url "$url" --quiet 2>"$tmp/ctl.err" &
  cp=$!; pids+=("$cp")
  sleep 0.5
  d0=$(socket_drops "$cp")
  sent=0
  if [ "$rate" -gt 0 ]; then
    ip netns exec "$ns" "$forge" --lcm-url "$url" --channel "$prefix/ARM_STATE" --garbage "$bytes" \
      --rate "$rate" --duration "$seconds" >"$tmp/forge.out" 2>&1
    sent=$(sed -n 's/.*garbage sent \([0-9]*\).*/\1/p' "$tmp/forge.out")
  else
    sleep "$seconds"
  fi
  sleep 0.3
  d1=$(socket_drops "$cp")
  wait "$pp" || true
  kill -TERM "$cp"; wait "$cp" || true
  refused=$(sed -n 's/.*inputs refused \([0-9]*\).*/\1/p' "$tmp/ctl.err" | tail -n 1)
  missed=$(sed -n 's/.*states missed \([0-9]*\).*/\1/p' "$tmp/ctl.err" | tail -n 1)
  cycles=$(sed -n 's/.*: \([0-9]*\) cycles.*/\1/p' "$tmp/ctl.err" | tail -n 1)
  kernel=$((d1 - d0))
  printf '%-8s %-8s %-8s %-10s %-8s %-8s %-8s\n' "$rate" "$sent" "${refused:-?}" \
    $((sent - ${refused:-0})) "$kernel" "${cycles:-?}" "${missed:-?}"
done
