# Sourced by the multi-host bus tests and benchmarks: makes N network namespaces ("hosts",
# <base>-h1 .. <base>-hN) joined by veth pairs to a Linux bridge in a namespace of its own
# (<base>-sw), as arm-launch --hosts does: host i is 10.213.1.i/24 on its eth0, lo and eth0 up
# with multicast on, a route for 224.0.0.0/4 on eth0, the bridge's multicast snooping off (else
# IGMP snooping may keep the group from a port). Nothing is made on the host's own interfaces.
# The caller deletes every namespace starting with <base>- in its EXIT trap (deleting a host
# namespace removes its veth pair; deleting the switch, the bridge) and defines skip() (exit 77).
#   make_hosts_netns <base> <n> <scratch dir>
# shellcheck source=reap_stale_netns.sh
. "$(dirname "${BASH_SOURCE[0]}")/reap_stale_netns.sh"
make_hosts_netns() {
  local base="$1" n="$2" tmp="$3" sw="$1-sw" i h
  reap_stale_netns
  ip netns add "$sw" 2>"$tmp/netns.err" || skip "ip netns add failed: $(cat "$tmp/netns.err")"
  ip -n "$sw" link set lo up &&
    ip -n "$sw" link add br0 type bridge &&
    ip -n "$sw" link set br0 type bridge mcast_snooping 0 &&
    ip -n "$sw" link set br0 up || { echo "FAIL: cannot make the bridge in $sw"; exit 1; }
  for i in $(seq 1 "$n"); do
    h="$base-h$i"
    ip netns add "$h" || { echo "FAIL: ip netns add $h"; exit 1; }
    ip -n "$sw" link add "h$i" type veth peer name eth0 netns "$h" &&
      ip -n "$sw" link set "h$i" master br0 &&
      ip -n "$sw" link set "h$i" up &&
      ip -n "$h" link set lo up &&
      ip -n "$h" link set lo multicast on &&
      ip -n "$h" addr add "10.213.1.$i/24" dev eth0 &&
      ip -n "$h" link set eth0 multicast on &&
      ip -n "$h" link set eth0 up &&
      ip -n "$h" route add 224.0.0.0/4 dev eth0 || { echo "FAIL: cannot set up host $h"; exit 1; }
  done
}
# ttl=1: one hop, across the bridge.
lcm_hosts_url="udpm://239.255.76.67:7667?ttl=1"
