"""arm-launch's main(): checks the scenario (arm-scenario check), picks the mode, runs it
(memq.run_memq or netns_mode.run_netns) and ends with the summary (summary.summarize)."""
import json
import os
import re
import shutil
import subprocess
import sys
import time

from . import layout
from .cli import parse
from .memq import run_memq
from .netns_mode import run_netns
from .processes import Stop, describe, say
from .summary import describe_mode, summarize

# A scenario name the default log path may use (the scenario loader's rule for name:).
PLAIN_NAME = re.compile(r"^(?!\.{1,2}$)[A-Za-z0-9_.-]+$")


def main(argv=None):
    """Runs arm-launch; returns its exit status (the top of launch/arm-launch lists them)."""
    args = parse(argv)
    build = os.path.abspath(args.build_dir)
    try:
        scenario_tool = layout.program(build, "launch/sim/arm-scenario")
        extra = ["--robots-dir", args.robots_dir] if args.robots_dir else []
        r = subprocess.run([scenario_tool] + extra + ["check", args.scenario, "--json"],
                           capture_output=True, text=True)
        if r.returncode != 0:
            sys.stderr.write(r.stderr)
            if r.returncode < 0 or not r.stderr.strip():
                say("error: arm-scenario check %s ended with %s and gave no reason"
                    % (args.scenario, describe(r.returncode)))
            return 2
        info = json.loads(r.stdout)
        # The name is the default log's file name: a plain one only (arm-scenario check says the
        # same), so that the log cannot land outside <build>/runs.
        if not args.log and not PLAIN_NAME.match(info["name"]):
            say("error: %s: key 'name': '%s' is not a plain file name: use letters, digits, '_', "
                "'-' and '.' (it names the run's log file; or give --log)" % (args.scenario, info["name"]))
            return 2
        duration = args.duration or info["duration"]
        if not duration:
            say("error: %s has no duration: give duration: in the file or --duration" % args.scenario)
            return 2
        clock = args.clock or info["clock"] or "lockstep"
        for i, q in sorted(args.arm_set_points.items()):
            if len(q) != info["dof"]:
                say("error: --arm-set-point %d: %d values, but robot %s has %d joints"
                    % (i, len(q), info["robot"], info["dof"]))
                return 2
        if not (args.netns or args.memq):
            if os.geteuid() == 0 and shutil.which("ip"):
                args.netns = True
                say("mode: --netns (the default as root): separate processes over udpm:// in a "
                    "private network namespace; --memq runs both nodes in one process")
            else:
                args.memq = True
                say("mode: --memq (the default without root: a network namespace needs root; "
                    "multicast is never used on the host's interfaces)")
        runs = os.path.join(os.getcwd(), "runs") if layout.INSTALLED else os.path.join(build, "runs")
        log = args.log or os.path.join(runs, info["name"] + ".lcm")
        os.makedirs(os.path.dirname(os.path.abspath(log)), exist_ok=True)
        if os.path.exists(log):
            os.remove(log)
        tty = sys.stderr.isatty()
        say("scenario %s (%s): robot %s, %s clock, %g s; log %s"
            % (info["name"], info["cites"] or info["description"], info["robot"], clock, duration, log))
        if info.get("actuators_assumed"):
            say("robot %s is a bare URDF (%s): its actuator data are ASSUMED (an ideal torque source "
                "per joint, gear ratio 1, no motor or friction, torque limit = the URDF's effort "
                "limit; model/README.md); give a robot file for sourced data"
                % (info["robot"], info["robot_file"]))
        args.run_mode = describe_mode(args, clock)
        common = extra + ["--clock", clock]
        if args.duration:
            common += ["--duration", repr(duration)]
        t0 = time.monotonic()
        if args.memq:
            rc = run_memq(build, args, common, log, tty)
        else:
            rc = run_netns(build, args, info, common, log, tty, clock)
        wall = time.monotonic() - t0
    except Stop as e:
        say("interrupted (%s)" % e)
        return 130
    except RuntimeError as e:
        say("error: %s" % e)
        return 3
    if rc not in (0, 130):
        return rc
    return summarize(rc, wall, scenario_tool, extra, args, info, duration, log)
