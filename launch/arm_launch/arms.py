"""--arms N: N arms, arm i on the channel prefix <scenario prefix>_<i> and (--bus per-arm, the
default) its own LCM URL, each with its own plant, controller and planner; the directory of the
arms (arm-directory on the well-known URL); --arm-set-point gives an arm its own set point."""
import re
from urllib.parse import urlsplit

from .processes import say


def parse_arm_set_points(ap, args):
    """args.arm_set_point ("I:q1,q2,...", repeatable) as {arm index: [q1, q2, ...]}; a usage error
    (ap.error) naming the bad one."""
    arm_set_points = {}
    for v in args.arm_set_point or []:
        m = re.match(r"^\s*(\d+)\s*:(.*)$", v)
        if not m:
            ap.error("--arm-set-point takes I:q1,q2,... (arm index, colon, joint values), got '%s'" % v)
        i = int(m.group(1))
        if i >= (args.arms or 1):
            ap.error("--arm-set-point %s: arm %d does not exist (arms 0..%d; --arms N)"
                     % (v, i, (args.arms or 1) - 1))
        if i in arm_set_points:
            ap.error("--arm-set-point: arm %d given twice" % i)
        try:
            q = [float(x) for x in m.group(2).split(",")]
        except ValueError:
            ap.error("--arm-set-point %s: not a comma-separated list of numbers" % v)
        if not all(abs(x) < float("inf") for x in q):
            ap.error("--arm-set-point %s: values must be finite" % v)
        arm_set_points[i] = q
    return arm_set_points


def set_point_option(q):
    """arm-controller's and arm-scenario report's --set-point for an arm's own set point."""
    return ["--set-point", ",".join(repr(x) for x in q)]


def arm_prefixes(args, info):
    """The channel prefix of every arm: the scenario's alone without --arms, else <prefix>_<i>."""
    if args.arms is None:
        return [info["prefix"]]
    return ["%s_%d" % (info["prefix"], i) for i in range(args.arms)]


# --bus per-arm: arm i on group ARM_GROUP_BASE.(77 + i // 250).(1 + i % 250), port ARM_PORT_BASE + i.
# The port matters most: on Linux a socket bound to a port receives the datagrams of every group
# any socket of the namespace has joined on that port (IP_MULTICAST_ALL), so arms on distinct
# groups but one port would still read each other's traffic.
ARM_GROUP_BASE = "239.255"
ARM_PORT_BASE = 7668  # the well-known URL (directory, one arm) is on 7667


def arm_url(base_url, i):
    """Arm i's own LCM URL: its own multicast group and port, the base URL's options (ttl)."""
    query = urlsplit(base_url).query
    return "udpm://%s.%d.%d:%d%s" % (ARM_GROUP_BASE, 77 + i // 250, 1 + i % 250, ARM_PORT_BASE + i,
                                     "?" + query if query else "")


def arm_urls(args, base_url):
    """The LCM URL of every arm: the base URL for all without --arms or with --bus shared, else
    one of its own per arm (arm_url)."""
    n = args.arms or 1
    if args.arms is None or args.bus == "shared":
        return [base_url] * n
    return [arm_url(base_url, i) for i in range(n)]


def directory_entries(prefixes, urls, robot, nodes):
    """arm-directory's --arm values: 'PREFIX URL ROBOT NODES' per arm; nodes(i) lists arm i's
    processes as program@namespace."""
    out = []
    for i, (p, u) in enumerate(zip(prefixes, urls)):
        out += ["--arm", "%s %s %s %s" % (p, u, robot, ",".join(nodes(i)))]
    return out


def logger_channel_regex(args, info):
    """The logger's channels: every arm's, and with --arms the arm directory (ARM_DIRECTORY)."""
    if args.arms is None:
        return channel_regex(args, info)
    return "(%s|ARM_DIRECTORY)" % channel_regex(args, info)


def channel_regex(args, info):
    """The channels of every arm, for the logger and the relay (an LCM regex on the whole name)."""
    if args.arms is None:
        return info["prefix"] + "/.*"
    return info["prefix"] + "_[0-9][0-9]*/.*"  # BRE and ERE alike


def key(many, node, i):
    """A child's name: the program's for one arm, "arm-plant[3]" for many."""
    return "%s[%d]" % (node, i) if many else node


def tag(many, i):
    """What goes before each echoed line of arm i's nodes."""
    return "[arm %d] " % i if many else ""


def say_arms(prefixes, urls, directory_url, ns_name):
    names = (", ".join(prefixes) if len(prefixes) <= 8
             else "%s ... %s" % (prefixes[0], prefixes[-1]))
    if len(set(urls)) == 1:
        bus = "on one bus (%s; --bus shared)" % urls[0]
    else:
        bus = ("each on its own LCM URL (%s .. %s)" % (urls[0], urls[-1]) if len(urls) > 1
               else "on its own LCM URL (%s)" % urls[0])
    say("%d arm%s %s: prefixes %s, each with its own arm-plant, arm-controller and arm-planner; "
        "one arm-logger records every URL" % (len(prefixes), "" if len(prefixes) == 1 else "s",
                                              bus, names))
    say("arm directory on ARM_DIRECTORY of %s (arm-directory); armctl: ip netns exec %s armctl "
        "--lcm-url '%s' --arm %s status" % (directory_url, ns_name, directory_url, prefixes[0]))
