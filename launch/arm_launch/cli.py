"""The command line: arm-launch's options, their checks, and what they imply (--relay, --hosts,
--arms, --pin split and the others that need separate processes set args.netns)."""
import argparse
import os
import shutil

from . import layout
from .arms import parse_arm_set_points
from .host_list import HostListError, parse_host_list


def parser():
    """arm-launch's argument parser (its --help is docs/cli/arm-launch.md)."""
    ap = argparse.ArgumentParser(
        prog="arm-launch", description="Run a scenario: plant, controller and logger; then a summary.")
    ap.add_argument("--version", action="version",
                    version="arm-launch %s (lyapunov-arm)" % layout.project_version())
    ap.add_argument("scenario", nargs="?", default=layout.FLAGSHIP,
                    help="scenario YAML (default: the flagship, launch/scenarios/hotswap_panda.yaml)")
    mode = ap.add_mutually_exclusive_group()
    mode.add_argument("--netns", action="store_true",
                      help="separate processes over udpm:// in a new network namespace (default as root)")
    mode.add_argument("--memq", action="store_true",
                      help="both nodes in one process over memq:// (arm-sim; default when not root)")
    ap.add_argument("--netns-name", help="name of the namespace to create (implies --netns; "
                    "default arm-launch-<pid>); it must not exist, and is deleted at the end")
    ap.add_argument("--relay", action="append", metavar="RULES",
                    help="run controller and planner in a second namespace joined to the plant's "
                    "through arm-relay with these fault rules ('REGEX:loss=0.1,delay=0.005;...', "
                    "repeatable; '' or 'none' = no faults); implies --netns")
    ap.add_argument("--relay-seed", type=int, default=1, help="seed of the relay's faults (default 1)")
    ap.add_argument("--hosts", nargs="?", type=int, const=3, metavar="N",
                    help="each group of processes in its own network namespace joined by a bridge, "
                         "as separate machines (implies --netns): 3 (the default) = plant and "
                         "logger / controller / planner; 2 = plant and logger / controller and "
                         "planner; see the top of this file")
    ap.add_argument("--host-list", metavar="FILE",
                    help="start each role's processes on the host a host list names, through its "
                         "command (ssh, ip netns exec, or local); see launch/arm_launch/host_list.py "
                         "for the format (implies --netns)")
    ap.add_argument("--arms", type=int, metavar="N",
                    help="N arms, arm i on prefix <scenario prefix>_<i>, each with its own "
                         "plant, controller and planner (--bus); one logger (implies --netns)")
    ap.add_argument("--bus", choices=["per-arm", "shared"],
                    help="with --arms: per-arm (the default) = every arm on an LCM URL of its own "
                         "(multicast group and port), found by prefix in the arm directory; "
                         "shared = every arm on one URL (every process reads every arm's "
                         "datagrams); with --relay, one arm-relay per URL")
    ap.add_argument("--arm-set-point", action="append", metavar="I:Q1,Q2,...",
                    help="arm I's own set point [rad] (its controller's --set-point); repeatable")
    ap.add_argument("--auth-key", metavar="FILE",
                    help="authenticated commands: the plant, controller and planner get this key file "
                         "(--auth-key): commands and selections are signed and unsigned ones refused")
    ap.add_argument("--viewer", nargs="?", type=int, const=8080, metavar="PORT",
                    help="serve the browser viewer on http://127.0.0.1:PORT/ (default port 8080) "
                         "next to the run; see the top of this file")
    ap.add_argument("--pin", choices=["split", "none"], default="none",
                    help="split: every arm-plant on the first CPU this launcher may use and every "
                         "arm-controller on the second (taskset), as the bus benchmark runs them; "
                         "none (the default): the scheduler places them")
    ap.add_argument("--log", help="LCM log to write (default: <build>/runs/<scenario>.lcm; "
                    "installed: ./runs/<scenario>.lcm)")
    ap.add_argument("--duration", type=float, help="[s] sim time (default: the scenario's)")
    ap.add_argument("--clock", choices=["lockstep", "realtime"],
                    help="override the scenario's clock (default: the scenario's, else lockstep)")
    ap.add_argument("--progress", type=float, default=1.0,
                    help="[s] wall time between progress lines (default 1; 0 = none)")
    ap.add_argument("--build-dir", default=os.environ.get("ARM_BUILD_DIR", os.path.join(layout.ROOT, "build")),
                    help="where the programs are built (default: $ARM_BUILD_DIR or build/)")
    ap.add_argument("--robots-dir", help="extra directory to search for robot files")
    ap.add_argument("--ignore-expect", action="store_true",
                    help="exit 0 even if an expectation of the scenario is not met")
    ap.add_argument("--no-report", action="store_true",
                    help="skip arm-scenario report on the log at the end (benchmarks; the "
                         "expectations are then not checked)")
    ap.add_argument("--start-timeout", type=float, default=10.0,
                    help="[s] how long to wait for the controller to start (default 10)")
    return ap


def parse(argv=None):
    """Parses and checks the command line; a usage error (exit 2) names what is wrong. Sets
    args.relay_rules (with --relay), args.arm_set_points ({arm: q}), args.pin_cpus ((plant's
    CPU, controller's CPU) with --pin split, else None) and args.netns for every option that
    needs separate processes."""
    ap = parser()
    args = ap.parse_args(argv)
    if args.duration is not None and not args.duration > 0:
        ap.error("--duration must be > 0")
    if args.viewer is not None and not 0 <= args.viewer <= 65535:
        ap.error("--viewer PORT must be in 0..65535")
    if args.relay is not None:
        if args.memq:
            ap.error("--relay needs separate processes in network namespaces; it cannot be used with --memq")
        args.netns = True
        args.relay_rules = [r.strip() for v in args.relay for r in v.split(";")
                            if r.strip() and r.strip() != "none"]
    if args.hosts is not None:
        if args.hosts not in (2, 3):
            ap.error("--hosts takes 2 or 3 (the number of host namespaces), got %d" % args.hosts)
        if args.memq:
            ap.error("--hosts needs separate processes in network namespaces; it cannot be used with --memq")
        if args.relay is not None:
            ap.error("--relay cannot be used with --hosts: the relay joins two namespaces itself; "
                     "use one or the other")
        args.netns = True
    args.host_list_parsed = None
    if args.host_list is not None:
        for flag, given in (("--memq", args.memq), ("--hosts", args.hosts is not None),
                            ("--relay", args.relay is not None), ("--viewer", args.viewer is not None)):
            if given:
                ap.error("--host-list cannot be used with %s (the host list says where every "
                         "process runs; start arm-viewer on the plant's host yourself)" % flag
                         if flag == "--viewer" else
                         "--host-list cannot be used with %s: the host list says where every "
                         "process runs" % flag)
        try:
            args.host_list_parsed = parse_host_list(args.host_list)
        except HostListError as e:
            ap.error(str(e))
        # The programs on the other hosts may start in another directory (ssh: the home).
        args.scenario = os.path.abspath(args.scenario)
        if args.log:
            args.log = os.path.abspath(args.log)
        args.netns = True
    if args.arms is not None:
        if not 1 <= args.arms <= 1000:
            ap.error("--arms must be in 1..1000, got %d" % args.arms)
        if args.memq:
            ap.error("--arms runs every arm's nodes as separate processes; it cannot be used with --memq")
        args.netns = True
    if args.bus is not None and args.arms is None:
        ap.error("--bus %s is for --arms N (one arm is on the launcher's URL)" % args.bus)
    if args.arms is not None and args.bus is None:
        args.bus = "per-arm"
    arm_set_points = parse_arm_set_points(ap, args)
    args.arm_set_points = arm_set_points
    if arm_set_points and args.memq:
        ap.error("--arm-set-point is for separate processes (--netns, --arms)")
    if arm_set_points:
        args.netns = True
    if args.netns_name:
        args.netns = True
    if args.auth_key:
        if args.memq:
            ap.error("--auth-key is for separate processes (--netns); the nodes in one process "
                     "share no bus with anyone else")
        args.netns = True
        args.auth_key = os.path.abspath(args.auth_key)

    args.pin_cpus = None
    if args.pin == "split":
        if args.memq:
            ap.error("--pin split places the plant's and the controller's processes; with --memq "
                     "they are one process (use --netns, or taskset on arm-sim)")
        cpus = sorted(os.sched_getaffinity(0))
        if len(cpus) < 2:
            ap.error("--pin split needs two CPUs, but this launcher may use only CPU %s (its "
                     "CPU affinity; run it without taskset, or give it two CPUs)"
                     % ",".join(map(str, cpus)))
        if not shutil.which("taskset"):
            ap.error("--pin split needs taskset (Debian package util-linux)")
        args.pin_cpus = (cpus[0], cpus[1])
        args.netns = True
    return args
