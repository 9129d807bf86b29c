"""--hosts: each group of processes in a network namespace of its own, joined by a bridge."""
import os
import shutil
import subprocess

from . import netns
from .netns import Netns, ip
from .processes import say

# --hosts: the datagrams cross a veth and the bridge: one hop, ttl=1, as between real machines.
HOSTS_URL = "udpm://239.255.76.67:7667?ttl=1"
HOSTS_SUBNET = "10.213.1"  # host i is HOSTS_SUBNET.i/24; private, and only inside our namespaces


class Hosts:
    """--hosts: N network namespaces (<base>-h1..hN), stand-ins for machines, each joined by a veth
    pair to a bridge in a namespace of its own (<base>-sw). Nothing is made on the host's own
    interfaces. close() deletes every namespace this made (which removes the veths and the
    bridge with them); setup() is separate from the constructor so that close() can always
    clean up a half-made set (an error or Ctrl-C in the middle)."""

    def __init__(self, base, n):
        self.base = base
        self.n = n
        self.switch = base + "-sw"
        self.names = ["%s-h%d" % (base, i + 1) for i in range(n)]
        self.made = []  # namespaces that exist, in the order made
        self.link_check_period = 0.5  # [s] between two looks at the links (ip -o link show)

    def setup(self):
        if shutil.which("ip") is None:
            raise RuntimeError("'ip' (iproute2) is not installed; use --memq")
        for nm in [self.switch] + self.names:
            if os.path.exists(os.path.join("/run/netns", nm)):
                raise RuntimeError("network namespace %s exists already (another run? pick another "
                                   "--netns-name)" % nm)
            # Recorded before it is made, so that a Ctrl-C during 'ip netns add' cannot leak it.
            self.made.append(nm)
            r = subprocess.run(["ip", "netns", "add", nm], capture_output=True, text=True)
            if r.returncode != 0:
                self.made.remove(nm)
                raise RuntimeError("ip netns add %s failed: %s (needs root; or use --memq)"
                                   % (nm, r.stderr.strip()))
        sw = self.switch
        ip(sw, "link", "set", "lo", "up")
        ip(sw, "link", "add", "br0", "type", "bridge")
        # With IGMP snooping on, the bridge forwards a group only to ports that joined it (by an
        # IGMP report it saw), and may drop the first datagrams: off, it floods multicast.
        ip(sw, "link", "set", "br0", "type", "bridge", "mcast_snooping", "0")
        ip(sw, "link", "set", "br0", "up")
        for i, h in enumerate(self.names, start=1):
            port = "h%d" % i  # the switch's end; the host's end is eth0 in its namespace
            ip(sw, "link", "add", port, "type", "veth", "peer", "name", "eth0", "netns", h)
            ip(sw, "link", "set", port, "master", "br0")
            ip(sw, "link", "set", port, "up")
            ip(h, "link", "set", "lo", "up")
            ip(h, "link", "set", "lo", "multicast", "on")
            ip(h, "addr", "add", "%s.%d/24" % (HOSTS_SUBNET, i), "dev", "eth0")
            ip(h, "link", "set", "eth0", "multicast", "on")
            ip(h, "link", "set", "eth0", "up")
            ip(h, "route", "add", "224.0.0.0/4", "dev", "eth0")

    def host(self, i):
        """A Netns-like handle on host i (1-based)."""
        h = Netns.__new__(Netns)
        h.name = self.names[i - 1]
        h.made = False  # closed by Hosts.close(), not by the handle
        return h

    def link_down(self):
        """{host name: why} for every host whose link to the switch is down now: its eth0 or the
        switch's port to it not up, or without carrier (a cable pulled, a port shut)."""
        down = {}
        for i, h in enumerate(self.names, start=1):
            for ns, dev, side in ((h, "eth0", "its eth0"), (self.switch, "h%d" % i, "the switch's port h%d" % i)):
                r = subprocess.run(["ip", "-n", ns, "-o", "link", "show", dev], capture_output=True,
                                   text=True)
                if r.returncode != 0:
                    down[h] = "%s is gone" % side
                    break
                flags = r.stdout.split("<", 1)[-1].split(">", 1)[0].split(",")
                if "UP" not in flags or "NO-CARRIER" in flags or "LOWER_UP" not in flags:
                    down[h] = "%s is down (%s)" % (side, ",".join(flags))
                    break
        return down

    def close(self):
        """Deletes every namespace made; returns the names that could not be deleted."""
        left = []
        for nm in reversed(self.made):
            r = subprocess.run(["ip", "netns", "del", nm], capture_output=True, text=True)
            if r.returncode != 0 and os.path.exists(os.path.join("/run/netns", nm)):
                left.append(nm)
        self.made = left
        return left



def bus_url(args):
    """The bus URL of a run: the host list's (ttl=1 unless it says otherwise), ttl=1 across
    --hosts' bridge, else ttl=0."""
    if getattr(args, "host_list_parsed", None):
        return args.host_list_parsed[0]
    return HOSTS_URL if args.hosts else netns.URL


def place_on_hosts(hosts, url):
    """Makes the host namespaces (hosts.setup()) and says where what runs. Returns the plant's and
    the logger's namespace, the controller's and the planner's; hosts.close() is the caller's,
    also when this fails half-way."""
    hosts.setup()
    n = hosts.n
    ns = hosts.host(1)  # the plant(s) and the logger; the viewer's bus
    controller_ns = hosts.host(2)
    planner_ns = hosts.host(3) if n >= 3 else controller_ns
    say("%d host namespaces on a bridge (in %s, multicast snooping off), %s: plant and "
        "arm-logger on %s (%s.1), controller on %s (%s.2), planner on %s (%s.%d); armctl: "
        "ip netns exec %s armctl --lcm-url '%s' status"
        % (n, hosts.switch, url, ns.name, HOSTS_SUBNET, controller_ns.name,
           HOSTS_SUBNET, planner_ns.name, HOSTS_SUBNET, 3 if n >= 3 else 2,
           controller_ns.name, url))
    return ns, controller_ns, planner_ns
