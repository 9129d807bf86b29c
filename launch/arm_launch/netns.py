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


def ip(ns, *cmd):
    """ip -n NS CMD...; a RuntimeError naming the command if it fails."""
    r = subprocess.run(["ip", "-n", ns] + list(cmd), capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeError("ip -n %s %s failed: %s" % (ns, " ".join(cmd), r.stderr.strip()))

