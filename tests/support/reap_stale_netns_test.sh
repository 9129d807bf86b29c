#!/usr/bin/env bash
# reap_stale_netns removes a namespace whose owner process is gone, with the process left in it,
# and keeps one whose owner runs. Exact: the namespaces are listed by name after the call.
set -u
skip() { echo "SKIP: $*"; exit 77; }
[ "$(id -u)" -eq 0 ] || skip "not running as root (network namespaces need it)"
command -v ip >/dev/null 2>&1 || skip "'ip' (iproute2) is not installed"
# shellcheck source=reap_stale_netns.sh
. "$(dirname "$0")/reap_stale_netns.sh"
sleep 0 & dead=$!
wait "$dead"
while [ -d "/proc/$dead" ]; do sleep 0 & dead=$!; wait "$dead"; done
stale="armreap_t${dead}_x" live="armreap_t$$_y"
cleanup() { ip netns del "$stale" 2>/dev/null; ip netns del "$live" 2>/dev/null; true; }
trap cleanup EXIT
ip netns add "$stale" 2>/dev/null || skip "ip netns add is refused here"
ip netns add "$live" || { echo "FAIL: ip netns add $live"; exit 1; }
ip netns exec "$stale" sleep 600 & orphan=$!
sleep 0.2
out=$(reap_stale_netns)
failures=0
names=$(ip netns list | awk '{print $1}')
if grep -qx "$stale" <<<"$names"; then echo "FAIL: $stale (owner $dead gone) was kept"; failures=$((failures + 1)); fi
if ! grep -qx "$live" <<<"$names"; then echo "FAIL: $live (owner $$ running) was removed"; failures=$((failures + 1)); fi
if kill -0 "$orphan" 2>/dev/null; then echo "FAIL: the process left in $stale still runs"; failures=$((failures + 1)); kill -9 "$orphan"; fi
[[ "$out" == *"removed $stale"* ]] || { echo "FAIL: no line names $stale: '$out'"; failures=$((failures + 1)); }
wait "$orphan" 2>/dev/null
[ "$failures" -eq 0 ] && echo "PASS: the stale namespace and its process are gone, the live one is kept"
exit $((failures > 0))
