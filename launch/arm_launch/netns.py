"""Network namespaces: one with multicast on its loopback (--netns, --relay) and the ip helper.

Multicast is only ever used inside namespaces this launcher makes and deletes."""
import shutil
import subprocess

# One namespace: multicast on its loopback only, ttl=0.
URL = "udpm://239.255.76.67:7667?ttl=0"


class Netns:
    """A network namespace whose loopback carries multicast; deleted by close()."""

    def __init__(self, name):
        self.name = name
        self.made = False
        if shutil.which("ip") is None:
            raise RuntimeError("'ip' (iproute2) is not installed; use --memq")
        r = subprocess.run(["ip", "netns", "add", name], capture_output=True, text=True)
        if r.returncode != 0:
            raise RuntimeError("ip netns add %s failed: %s (needs root; or use --memq)"
                               % (name, r.stderr.strip()))
        self.made = True
        for cmd in (["link", "set", "lo", "up"], ["link", "set", "lo", "multicast", "on"],
                    ["route", "add", "224.0.0.0/4", "dev", "lo"]):
            r = subprocess.run(["ip", "-n", name] + cmd, capture_output=True, text=True)
            if r.returncode != 0:
                self.close()
                raise RuntimeError("ip -n %s %s failed: %s" % (name, " ".join(cmd), r.stderr.strip()))

    def exec(self, argv):
        return ["ip", "netns", "exec", self.name] + argv

    def close(self):
        if self.made:
            subprocess.run(["ip", "netns", "del", self.name], capture_output=True)
            self.made = False


def udp_counters(ns):
    """The UDP counters of namespace ns (/proc/net/snmp is per network namespace) as a dict
    (InDatagrams, InErrors, RcvbufErrors, ...); {} if they cannot be read."""
    r = subprocess.run(["ip", "netns", "exec", ns, "cat", "/proc/net/snmp"], capture_output=True,
                       text=True)
    rows = [line.split()[1:] for line in r.stdout.splitlines() if line.startswith("Udp:")]
    if r.returncode != 0 or len(rows) != 2 or len(rows[0]) != len(rows[1]):
        return {}
    try:
        return {k: int(v) for k, v in zip(rows[0], rows[1])}
    except ValueError:
        return {}


def say_udp(say, names):
    """One line per namespace: the datagrams its sockets received and those the kernel dropped
    for a full socket receive buffer (a reader that fell behind: what LCM cannot see)."""
    for nm in names:
        c = udp_counters(nm)
        if c:
            say("UDP in namespace %s: %d datagrams received, %d dropped for a full receive buffer"
                % (nm, c.get("InDatagrams", 0), c.get("RcvbufErrors", 0)))


def ip(ns, *cmd):
    """ip -n NS CMD...; a RuntimeError naming the command if it fails."""
    r = subprocess.run(["ip", "-n", ns] + list(cmd), capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeError("ip -n %s %s failed: %s" % (ns, " ".join(cmd), r.stderr.strip()))

