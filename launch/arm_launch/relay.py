"""--relay: the controller and the planner in a second namespace, joined to the plant's by
arm-relay both ways with fault rules; its counts per direction and channel at the end. One relay
per LCM URL: with --arms and --bus per-arm, one for the well-known URL (the arm directory) and
one for each arm's own URL, all with the same rules and seed."""
import re

from .processes import Child, say, wait_started


def relay_routes(many, url, urls, prefixes, channels, directory_channels):
    """[(child name, URL, channel regex)] of the relays a run needs: one for the run's URL
    (channels: every arm's and, with many arms, the directory) when every arm is on it, else one
    for the well-known URL (the directory alone) and one per arm's URL (its prefix's channels)."""
    if not many or len(set(urls)) == 1:
        return [("arm-relay", url, directory_channels if many else channels)]
    routes = [("arm-relay[directory]", url, "ARM_DIRECTORY")]
    for i, (u, p) in enumerate(zip(urls, prefixes)):
        routes.append(("arm-relay[%d]" % i, u, re.escape(p) + "/.*"))
    return routes


def start_relays(children, relay_bin, routes, ns, ctl_ns, args, tty):
    """Starts one arm-relay per route between ns (side A, the plant's) and ctl_ns (side B) and
    waits for each one's banner; False (having said why) if one did not start."""
    say("plant in namespace %s, controller and planner in %s, %s between them (%s, seed %d)"
        % (ns.name, ctl_ns.name, "arm-relay" if len(routes) == 1 else "%d arm-relays (one per "
           "LCM URL)" % len(routes), "; ".join(args.relay_rules) or "no faults", args.relay_seed))
    for name, url, channels in routes:
        argv = [relay_bin, "--from", url, "--to", url, "--netns-a", ns.name, "--netns-b",
                ctl_ns.name, "--both-ways", "--channel", channels, "--seed", str(args.relay_seed)]
        for r in args.relay_rules:
            argv += ["--rule", r]
        children[name] = Child(name, argv, tty, echo=False)
    return all(wait_started(children[name], args.start_timeout) for name, _, _ in routes)


def say_counts(children):
    """Prints every stopped relay's counts (what it received, dropped, ... per direction)."""
    for name, relay in children.items():
        if not name.startswith("arm-relay"):
            continue
        where = "" if name == "arm-relay" else name[len("arm-relay"):] + " "
        for line in relay.lines:
            if line.startswith("arm-relay A->B") or line.startswith("arm-relay B->A") or \
                    line.startswith("arm-relay: pending"):
                say("relay %s(A = plant side, B = controller side): %s"
                    % (where, re.sub(r"^arm-relay:? ", "", line)))
