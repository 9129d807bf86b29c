"""The run's record and report: the run mode written into the log's provenance, and the summary
at the end (arm-scenario report on the log, per arm with --arms) with the exit status."""
import os
import re
import subprocess
import sys

from .arms import arm_prefixes, set_point_option
from .processes import say


def summarize(rc, wall, scenario_tool, extra, args, info, duration, log):
    """After a run that ended with rc (0 or 130) in wall [s]: the wall-time line and arm-scenario
    report on the log. Returns the launcher's exit status (0, 1 an expectation failed, 3, 130)."""
    say("ran %g s of sim time in %.2f s of wall time (real-time factor %.2f)"
        % (duration, wall, duration / wall if wall > 0 else float("inf")))
    if not os.path.exists(log):
        say("error: no log was written to %s" % log)
        return 3
    if args.no_report:
        say("log %s (--no-report: the expectations were not checked)" % log)
        return 130 if rc == 130 else 0
    if args.arms is not None:
        code = report_arms(scenario_tool, extra, args, info, duration, log)
        if rc == 130:
            return 130
        if code == 1:
            return 0 if args.ignore_expect else 1
        return code
    cmd = [scenario_tool] + extra + ["report", args.scenario, log]
    if args.duration:
        cmd += ["--duration", repr(duration)]
    report = subprocess.run(cmd, text=True)
    if rc == 130:
        return 130
    if report.returncode == 1:
        return 0 if args.ignore_expect else 1
    return 0 if report.returncode == 0 else 3


def describe_mode(args, clock):
    """How this run is started, for the log's provenance ("arm-launch --netns, lockstep clock")."""
    if args.memq:
        mode = "--memq"
    elif args.hosts:
        mode = "--hosts %d" % args.hosts
    elif args.host_list:
        mode = "--host-list %s" % args.host_list
    else:
        mode = "--netns"
    if args.relay is not None:
        mode += " --relay '%s'" % ";".join(args.relay_rules)
    if args.arms is not None:
        mode += " --arms %d --bus %s" % (args.arms, args.bus)
    if args.auth_key:
        mode += " --auth-key"
    return "arm-launch %s, %s clock" % (mode, clock)


def report_arms(scenario_tool, extra, args, info, duration, log):
    """--arms: arm-scenario report for each arm on its prefix (--prefix), with the set point its
    controller was started with (--set-point) for an arm that has its own. Prints each report and
    a tally line per arm. Returns 0, 1 (an expectation failed) or 3."""
    prefixes = arm_prefixes(args, info)
    if args.arm_set_points and re.search(r"at:\s*[-+0-9.eE]+\s*,\s*set_point", open(args.scenario).read()):
        say("note: the scenario has timed set_point events, which replace --arm-set-point from their "
            "time on, in each controller and in its report alike")
    failed = 0
    broken = 0
    for i, p in enumerate(prefixes):
        own = args.arm_set_points.get(i)
        say("arm %d (prefix %s)%s:" % (i, p, "" if own is None else
                                        ", its own set point %s" % ",".join("%g" % x for x in own)))
        cmd = [scenario_tool] + extra + ["report", args.scenario, log, "--prefix", p]
        if own is not None:
            cmd += set_point_option(own)
        if args.duration:
            cmd += ["--duration", repr(duration)]
        r = subprocess.run(cmd, capture_output=True, text=True)
        sys.stderr.write(r.stderr)
        sys.stdout.write(r.stdout)
        if r.returncode not in (0, 1):
            broken += 1
            continue
        tally = re.search(r"^scenario .*: (all (\d+) expectations met|(\d+) of (\d+) expectations NOT met)$",
                          r.stdout, re.M)
        if r.returncode == 0:
            print("arm %d (%s): all %s expectations met" % (i, p, tally.group(2) if tally else "the"))
        else:
            print("arm %d (%s): %s of %s expectations NOT met"
                  % (i, p, tally.group(3) if tally else "some", tally.group(4) if tally else "the"))
            failed += 1
    if broken:
        return 3
    if failed:
        say("%d of %d arms did not meet every expectation" % (failed, len(prefixes)))
        return 1
    return 0
