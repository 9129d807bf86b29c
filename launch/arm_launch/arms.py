"""--arms N: N arms on one bus, arm i on the channel prefix <scenario prefix>_<i>, each with its
own plant, controller and planner; --arm-set-point gives an arm its own set point."""
import re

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


def say_arms(prefixes):
    say("%d arms on one bus: prefixes %s, each with its own arm-plant, arm-controller and "
        "arm-planner; one arm-logger" % (len(prefixes), ", ".join(prefixes) if len(prefixes) <= 8
                                          else "%s ... %s" % (prefixes[0], prefixes[-1])))
