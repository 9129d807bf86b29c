# Sourced by the bus tests: makes a network namespace whose loopback carries LCM multicast, so
# udpm:// traffic never touches the host's interfaces. The caller deletes it (ip netns del) in
# its EXIT trap and defines skip() (exit 77) for machines that cannot make namespaces.
#   require_netns_tools                         skip() unless root with `ip` (iproute2)
#   make_multicast_netns <name> <scratch dir>
require_netns_tools() {
  [ "$(id -u)" -eq 0 ] || skip "not running as root"
  command -v ip >/dev/null 2>&1 || skip "'ip' (iproute2) is not installed"
}
# shellcheck source=reap_stale_netns.sh
. "$(dirname "${BASH_SOURCE[0]}")/reap_stale_netns.sh"
make_multicast_netns() {
  local ns="$1" tmp="$2"
  reap_stale_netns
  ip netns add "$ns" 2>"$tmp/netns.err" || skip "ip netns add failed: $(cat "$tmp/netns.err")"
  ip -n "$ns" link set lo up || { echo "FAIL: cannot bring lo up in $ns"; exit 1; }
  ip -n "$ns" link set lo multicast on || { echo "FAIL: cannot enable multicast on lo in $ns"; exit 1; }
  ip -n "$ns" route add 224.0.0.0/4 dev lo || { echo "FAIL: cannot add the multicast route in $ns"; exit 1; }
}
# ttl=0: datagrams stay on the namespace's loopback.
lcm_netns_url="udpm://239.255.76.67:7667?ttl=0"
