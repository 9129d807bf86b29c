"""--memq: the scenario's nodes in one process (arm-sim) over memq://; arm-sim writes the log."""
import signal
import time

from .layout import program
from .processes import Child, Stop, describe, say, viewer_started


def run_memq(build, args, common, log, tty):
    viewer = ["--viewer", str(args.viewer)] if args.viewer is not None else []
    sim = Child("arm-sim", [program(build, "launch/sim/arm-sim"), args.scenario, "--log", log,
                            "--run-mode", args.run_mode, "--progress", repr(args.progress)]
                + viewer + common, tty)
    if viewer and not viewer_started(sim, args, log):
        sim.stop(signal.SIGTERM)
        return 3
    try:
        while sim.running():
            time.sleep(0.05)
    except Stop as e:
        say("interrupted (%s): stopping arm-sim" % e)
        sim.stop(signal.SIGINT)
        return 130
    rc = sim.stop()
    if rc != 0:
        say("arm-sim failed (%s)" % describe(rc))
        return 3
    return 0

