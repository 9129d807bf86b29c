"""--relay: the controller and the planner in a second namespace, joined to the plant's by
arm-relay both ways with fault rules; its counts per direction and channel at the end."""
import re

from .processes import Child, say, wait_started


def start_relay(children, relay_bin, url, ns, ctl_ns, channels, args, tty):
    """Starts arm-relay between ns (side A, the plant's) and ctl_ns (side B) for the channels
    (an LCM regex) and waits for its banner; False (having said why) if it did not start."""
    argv = [relay_bin, "--from", url, "--to", url, "--netns-a", ns.name, "--netns-b", ctl_ns.name,
            "--both-ways", "--channel", channels, "--seed", str(args.relay_seed)]
    for r in args.relay_rules:
        argv += ["--rule", r]
    say("plant in namespace %s, controller and planner in %s, arm-relay between them (%s, seed %d)"
        % (ns.name, ctl_ns.name, "; ".join(args.relay_rules) or "no faults", args.relay_seed))
    children["arm-relay"] = Child("arm-relay", argv, tty, echo=False)
    return wait_started(children["arm-relay"], args.start_timeout)


def say_counts(relay):
    """Prints the stopped relay's counts (what it received, dropped, ... per direction)."""
    for line in relay.lines:
        if line.startswith("arm-relay A->B") or line.startswith("arm-relay B->A") or \
                line.startswith("arm-relay: pending"):
            say("relay (A = plant side, B = controller side): " + re.sub(r"^arm-relay:? ", "", line))
