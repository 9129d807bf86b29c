"""--host-list FILE: each role's processes started on the machine a host list names, through the
command that runs a program there (ssh on real machines; ip netns exec for namespaces standing
in for them, as the tests do).

The file, one host per line ('#' starts a comment, blank lines are skipped):

    url  udpm://239.255.76.67:7667?ttl=1          (optional; this is the default)
    rig1 plant,logger   ssh -tt -o BatchMode=yes operator@rig1
    rig2 controller     ssh -tt -o BatchMode=yes operator@rig2
    rig3 planner        local

A host line is NAME ROLES COMMAND...: ROLES a comma-separated list of plant, logger, controller
and planner (each given to exactly one host; the logger must be with the plant, which the arm
directory also joins), COMMAND the prefix that runs a program on that machine ('local' for this
one), split as a shell would (shlex) but not run by one. Every machine must have the programs and
the scenario at the paths this launcher uses (an identical or shared checkout or install).
Stopping a program means signalling the local COMMAND process: with ssh, -tt gives the remote
program a terminal, so that it gets SIGHUP when the launcher's ssh ends."""
import shlex
import subprocess

from .hosts import HOSTS_URL
from .processes import say

ROLES = ("plant", "logger", "controller", "planner")


class HostListError(ValueError):
    """A host list that cannot be used; the message names the file, the line and the reason."""


class RemoteHost:
    """A Netns-like handle (name, exec) on one host of the list; nothing to delete."""

    def __init__(self, name, prefix):
        self.name = name
        self.prefix = prefix
        self.made = False

    def exec(self, argv):
        return self.prefix + argv


def parse_host_list(path):
    """(url, [(name, roles, prefix)]) from the file at path; HostListError naming the line."""
    try:
        with open(path) as f:
            lines = f.read().splitlines()
    except OSError as e:
        raise HostListError("%s: cannot read the host list: %s" % (path, e.strerror))
    url, hosts, given = HOSTS_URL, [], {}
    for number, raw in enumerate(lines, start=1):
        where = "%s:%d" % (path, number)
        try:
            words = shlex.split(raw, comments=True)
        except ValueError as e:
            raise HostListError("%s: %s" % (where, e))
        if not words:
            continue
        if words[0] == "url":
            if len(words) != 2 or not words[1].startswith("udpm://"):
                raise HostListError("%s: 'url' takes one udpm:// URL, got %s" % (where, " ".join(words[1:]) or "nothing"))
            url = words[1]
            continue
        if len(words) < 3:
            raise HostListError("%s: a host line is NAME ROLES COMMAND... (or NAME ROLES local), "
                                "got '%s'" % (where, raw.strip()))
        name, roles = words[0], words[1].split(",")
        if any(name == h[0] for h in hosts):
            raise HostListError("%s: host '%s' is listed twice" % (where, name))
        for r in roles:
            if r not in ROLES:
                raise HostListError("%s: unknown role '%s' (roles: %s)" % (where, r, ", ".join(ROLES)))
            if r in given:
                raise HostListError("%s: role '%s' is given to host '%s' already (line %d)"
                                    % (where, r, given[r][0], given[r][1]))
            given[r] = (name, number)
        prefix = [] if words[2:] == ["local"] else words[2:]
        hosts.append((name, roles, prefix))
    missing = [r for r in ROLES if r not in given]
    if missing:
        raise HostListError("%s: no host runs %s (every role on exactly one host: %s)"
                            % (path, ", ".join(missing), ", ".join(ROLES)))
    if given["logger"][0] != given["plant"][0]:
        raise HostListError("%s: the logger must run on the plant's host ('%s'), not on '%s' "
                            "(the log holds what the plant saw)"
                            % (path, given["plant"][0], given["logger"][0]))
    return url, hosts


class HostList:
    """The hosts of a --host-list file, with the interface of hosts.Hosts that the run uses:
    names (the plant's host first), host(i), link_down() and close()."""

    def __init__(self, url, entries, probe_timeout=2.0):
        self.url = url
        self.entries = entries
        self.probe_timeout = probe_timeout
        by_role = {r: name for name, roles, _ in entries for r in roles}
        first = by_role["plant"]
        self.names = [first] + [name for name, _, _ in entries if name != first]
        self.handles = {name: RemoteHost(name, prefix) for name, _, prefix in entries}
        self.by_role = by_role
        self.made = []  # nothing to delete
        self.switch = None  # no bridge of ours (hosts.Hosts has one)
        # [s] between two probes of every host (each runs a program there; over ssh, a login)
        self.link_check_period = 2.0

    def place(self):
        """The handles of the plant's (and logger's), the controller's and the planner's hosts;
        says where what runs."""
        ns = self.handles[self.by_role["plant"]]
        controller_ns = self.handles[self.by_role["controller"]]
        planner_ns = self.handles[self.by_role["planner"]]
        say("host list: %s; plant and arm-logger on %s, controller on %s, planner on %s"
            % (self.url, ns.name, controller_ns.name, planner_ns.name))
        for name, _, prefix in self.entries:
            say("  %s: %s" % (name, " ".join(shlex.quote(w) for w in prefix) or "local"))
        return ns, controller_ns, planner_ns

    def check_reachable(self):
        """{host: why} for every host whose command does not run a program (tried with 'true')."""
        bad = {}
        for name, _, prefix in self.entries:
            why = self._run(prefix + ["true"])
            if why:
                bad[name] = why
        return bad

    def link_down(self):
        """{host name: why} for every host that cannot be reached through its command, or whose
        interfaces other than lo have no carrier (ip -o link show, run there)."""
        down = {}
        for name, _, prefix in self.entries:
            if not prefix:
                continue  # the launcher's own machine: nothing between the launcher and it
            try:
                r = subprocess.run(prefix + ["ip", "-o", "link", "show"], capture_output=True,
                                   text=True, timeout=self.probe_timeout)
            except subprocess.TimeoutExpired:
                down[name] = "not reachable: its command did not answer within %g s" % self.probe_timeout
                continue
            except OSError as e:
                down[name] = "its command cannot run: %s" % e.strerror
                continue
            if r.returncode != 0:
                down[name] = "not reachable: %s" % (r.stderr.strip().splitlines() or ["exit %d" % r.returncode])[-1]
                continue
            links = [line for line in r.stdout.splitlines() if ": lo:" not in line]
            if links and not any("LOWER_UP" in line for line in links):
                down[name] = "no interface with a carrier (%s)" % ", ".join(
                    line.split(":")[1].strip() for line in links if ":" in line)
        return down

    def close(self):
        return []

    def _run(self, argv):
        try:
            r = subprocess.run(argv, capture_output=True, text=True, timeout=self.probe_timeout * 5)
        except subprocess.TimeoutExpired:
            return "'%s' did not end within %g s" % (" ".join(argv), self.probe_timeout * 5)
        except OSError as e:
            return "'%s' cannot run: %s" % (argv[0], e.strerror)
        if r.returncode != 0:
            return "'%s' ended with exit %d: %s" % (" ".join(argv), r.returncode,
                                                     r.stderr.strip() or "no message")
        return ""
