"""--netns and the modes built on it (--relay, --hosts, --arms, --pin split): every node a separate
process over udpm:// inside network namespaces this launcher makes and always deletes.

The order: the namespaces (one; two joined by arm-relay; or the --hosts bridge), the relay, the
arm directory (--arms), the logger (waited for: it must record from the first message), the
viewer, every controller and planner (waited for), then the plants; the run ends when the plants
have; everything is stopped in order (processes.stop_in_order) and the namespaces are deleted, on
success, error and Ctrl-C.

With --arms and --bus per-arm (the default) every arm's nodes use an LCM URL of their own
(arms.arm_url), so that a process reads its own arm's datagrams only; the well-known URL
(self.url) carries the arm directory, which arm-directory publishes, and the logger records it and
every arm's URL into one log."""
import os
import signal
import time

from . import arms, netns
from .host_list import HostList
from .hosts import Hosts, bus_url, place_on_hosts
from .layout import program
from .netns import Netns
from .processes import (Child, Stop, catch_signals, describe, say, stop_in_order, viewer_started,
                        wait_started)
from .relay import relay_routes, say_counts, start_relays


def common_controller(common):
    # The controller takes --clock; --duration is the plant's (the controller runs until stopped).
    out, skip = [], False
    for i, a in enumerate(common):
        if skip:
            skip = False
            continue
        if a == "--duration":
            skip = True
            continue
        out.append(a)
    return out


def viewer_plugins(info):
    """--plugin FILE for each of the scenario's controller.plugins (arm-scenario check --json gives
    them as absolute files), so that the viewer offers the laws the controller loaded."""
    out = []
    for p in info.get("plugins", []):
        out += ["--plugin", p]
    return out


def run_netns(build, args, info, common, log, tty, clock):
    """Runs the scenario as separate processes; returns 0, 3 (a process failed) or 130."""
    return NetnsRun(build, args, info, common, log, tty, clock).run()


class NetnsRun:
    """One run: the programs, the bus, the namespaces and the children (by name)."""

    def __init__(self, build, args, info, common, log, tty, clock):
        self.args, self.info, self.common, self.log, self.tty = args, info, common, log, tty
        self.auth = ["--auth-key", args.auth_key] if args.auth_key else []
        self.plant_bin = program(build, "plant/node/arm-plant")
        self.controller_bin = program(build, "controller/node/arm-controller")
        self.planner_bin = program(build, "planner/node/arm-planner")
        self.logger_bin = program(build, "tools/arm_logger/arm-logger")
        self.relay_bin = program(build, "tools/arm_relay/arm-relay") if args.relay is not None else None
        self.viewer_bin = program(build, "tools/arm_viewer/arm-viewer") if args.viewer is not None else None
        self.name = args.netns_name or "arm-launch-%d" % os.getpid()
        self.prefixes = arms.arm_prefixes(args, info)
        self.many = args.arms is not None
        self.url = bus_url(args)  # the well-known URL: the one arm's, the directory's
        self.urls = arms.arm_urls(args, self.url)  # every arm's
        self.directory_bin = program(build, "tools/arm_directory/arm-directory") if self.many else None
        self.where = {}  # arm-plant / arm-controller / arm-planner -> its namespace's name
        self.clock = clock
        self.children = {}
        self.hosts = None  # --hosts: watched for a link that goes down (watch)
        self.links_down = {}

    def run(self):
        args, children = self.args, self.children
        ns = None
        ctl_ns = None
        hosts = None
        interrupted = False
        failed = False
        results = {}
        try:
            if args.hosts:
                hosts = Hosts(self.name, args.hosts)
                ns, controller_ns, planner_ns = place_on_hosts(hosts, self.url)
            elif args.host_list_parsed:
                hosts = HostList(*args.host_list_parsed)
                unreachable = hosts.check_reachable()
                for h, why in sorted(unreachable.items()):
                    say("error: host %s of %s: %s" % (h, args.host_list, why))
                if unreachable:
                    return 3
                ns, controller_ns, planner_ns = hosts.place()
            else:
                ns = Netns(self.name)
                if self.relay_bin:
                    ctl_ns = Netns(self.name + "-ctl")
                controller_ns = planner_ns = ctl_ns or ns  # where the controller and the planner run
                say("network namespace %s, %s (armctl: ip netns exec %s armctl --lcm-url '%s' status)"
                    % (controller_ns.name, self.url, controller_ns.name, self.url))
            self.where = {"arm-plant": ns.name, "arm-controller": controller_ns.name,
                          "arm-planner": planner_ns.name}
            if self.many:
                arms.say_arms(self.prefixes, self.urls, self.url, controller_ns.name)
            if self.relay_bin:
                routes = relay_routes(self.many, self.url, self.urls, self.prefixes,
                                      arms.channel_regex(args, self.info),
                                      arms.logger_channel_regex(args, self.info))
                if not start_relays(children, self.relay_bin, routes, ns, ctl_ns, args, self.tty):
                    return 3
            if self.many and not self.start_directory(ns):
                return 3
            if not self.start_logger(ns):
                return 3
            self.place()
            if self.viewer_bin and not self.start_viewer(ns):
                return 3
            if not self.start_nodes(controller_ns, planner_ns):
                return 3
            t_plants = time.monotonic()
            self.hosts = hosts
            failed = self.watch(self.start_plants(ns))
            self.say_aggregate(time.monotonic() - t_plants)
            time.sleep(0.3)  # the plant's last datagrams reach the logger
        except Stop as e:
            say("interrupted (%s): stopping plant, controller, planner, logger" % e)
            interrupted = True
        finally:
            # Stop in order (the plant's last state reaches the log), then always remove the namespace.
            signal.signal(signal.SIGINT, signal.SIG_IGN)
            signal.signal(signal.SIGTERM, signal.SIG_IGN)
            results = stop_in_order(children)
            say_counts(children)
            if hosts is not None:
                netns.say_udp(say, [nm for nm in hosts.made if nm != hosts.switch])
            else:
                netns.say_udp(say, [n.name for n in (ns, ctl_ns) if n is not None and n.made])
            left = []
            if hosts is not None:
                left = hosts.close()
            for n in (ctl_ns, ns if hosts is None else None):
                if n is not None:
                    n.close()
                    if n.made:
                        left.append(n.name)
            catch_signals()
            for nm in left:
                say("warning: could not delete namespace %s" % nm)
        for nm, rc in results.items():
            if rc != 0:
                if not interrupted:
                    say("%s ended with %s" % (nm, describe(rc)))
                    failed = True
        if interrupted:
            return 130
        return 3 if failed else 0

    def start_directory(self, ns):
        """arm-directory on the well-known URL, in the plant's namespace (reachable from every
        host); False if it did not start."""
        def nodes(i):
            return ["%s@%s" % (node, self.where[node])
                    for node in ("arm-plant", "arm-controller", "arm-planner")]
        argv = [self.directory_bin, "--lcm-url", self.url] + arms.directory_entries(
            self.prefixes, self.urls, self.info["robot"], nodes)
        self.children["arm-directory"] = Child("arm-directory", ns.exec(argv), self.tty, echo=False)
        return wait_started(self.children["arm-directory"], self.args.start_timeout)

    def say_aggregate(self, wall):
        """The plants' aggregate rate: sim seconds of every arm per wall second, from starting the
        plants to the last one's end (start-up of the plants included)."""
        duration = self.args.duration or self.info["duration"]
        n = len(self.prefixes)
        if wall > 0 and duration:
            say("plants: %d arm%s x %g s of sim time in %.3f s of wall time (from the plants' "
                "start to the last one's end): %.3f sim s per wall s in all"
                % (n, "" if n == 1 else "s", duration, wall, n * duration / wall))

    def start_logger(self, ns):
        """arm-logger next to the plant(s); False if it did not start."""
        args = self.args
        # The logger is the slowest reader (it writes to disk): arm-logger holds up to 100,000
        # received messages for its writer (lcm-logger drops at 30) and asks the kernel for an
        # 8 MiB socket buffer (capped by net.core.rmem_max). Its banner says it has subscribed.
        # --scenario: its first event is the run's provenance (scenario, robot, build), which it
        # writes into the file itself, before anything from the bus.
        robots = ["--robots-dir", args.robots_dir] if args.robots_dir else []
        # --arms: the well-known URL (the directory) and every arm's URL, into the one file.
        urls = []
        for u in [self.url] + (self.urls if self.many else []):
            if u not in urls:
                urls += [u]
        url_opts = [a for u in urls for a in ("--lcm-url", u)]
        self.children["arm-logger"] = Child("arm-logger", ns.exec(
            [self.logger_bin, "-f"] + url_opts + ["--channel", arms.logger_channel_regex(args, self.info),
             "--scenario", args.scenario, "--run-mode", args.run_mode] + robots + [self.log]),
            self.tty, echo=False)
        return wait_started(self.children["arm-logger"], args.start_timeout)

    def place(self):
        """The nodes' priority (self.nice) and CPUs (self.pin_plant, self.pin_controller)."""
        # Lockstep: the nodes run as fast as they can and the logger, outside their loop, must keep
        # up; on a loaded machine lcm-logger fell behind and dropped datagrams (a fifth of them).
        # Lower the nodes' priority so that the logger runs first: the loop then waits for it.
        # Realtime nodes keep their priority (their timing matters more than the log's).
        self.nice = ["nice", "-n", "10"] if self.clock == "lockstep" else []
        # --pin split: the plant on one CPU and the controller on another. LCM's receive thread
        # and the node's thread then hand each datagram over on one CPU, which the bus benchmark
        # measured at 5-7 us a hop against 16 us when the scheduler spreads them (README
        # "Benchmarks").
        self.pin_plant = self.pin_controller = []
        if self.args.pin_cpus:
            self.pin_plant = ["taskset", "-c", str(self.args.pin_cpus[0])]
            self.pin_controller = ["taskset", "-c", str(self.args.pin_cpus[1])]
            say("pinning: arm-plant on CPU %d, arm-controller on CPU %d (--pin split)" % self.args.pin_cpus)

    def start_viewer(self, ns):
        """arm-viewer on the host, its bus inside ns; False if it did not start."""
        args = self.args
        # On the host, its bus inside the plant's namespace: the page is on the host's
        # 127.0.0.1, where the browser is (in the namespace, 127.0.0.1 is its own loopback).
        robots = ["--robots-dir", args.robots_dir] if args.robots_dir else []
        self.children["arm-viewer"] = Child("arm-viewer", [
            self.viewer_bin, "--netns", ns.name, "--lcm-url", self.urls[0], "--prefix", self.prefixes[0],
            "--robot", self.info["robot"], "--port", str(args.viewer)] + robots
            + viewer_plugins(self.info) + self.auth, self.tty)
        return viewer_started(self.children["arm-viewer"], args, self.log)

    def start_nodes(self, controller_ns, planner_ns):
        """Every arm's controller and planner, waited for; False if one died or was late."""
        args, children, many = self.args, self.children, self.many
        for i, p in enumerate(self.prefixes):
            arm_opts = ["--prefix", p] if many else []
            if i in args.arm_set_points:
                set_point = arms.set_point_option(args.arm_set_points[i])
            else:
                set_point = []
            name = arms.key(many, "arm-controller", i)
            children[name] = Child(name, controller_ns.exec(
                self.pin_controller + self.nice + [self.controller_bin, "--scenario", args.scenario,
                                                   "--lcm-url", self.urls[i]]
                + arm_opts + set_point + common_controller(self.common) + self.auth), self.tty,
                tag=arms.tag(many, i))
            name = arms.key(many, "arm-planner", i)
            children[name] = Child(name, planner_ns.exec(
                self.nice + [self.planner_bin, "--scenario", args.scenario, "--lcm-url", self.urls[i]]
                + arm_opts + self.auth), self.tty, tag=arms.tag(many, i))
        waiting = [c for n, c in children.items() if n.startswith(("arm-controller", "arm-planner"))]
        deadline = time.monotonic() + args.start_timeout
        while not all(c.banner.is_set() for c in waiting):
            failed = False
            for c in children.values():
                if not c.running():
                    say("%s died at start (%s)" % (c.name, describe(c.proc.returncode)))
                    failed = True
            if failed:
                return False
            if time.monotonic() > deadline:
                late = [c.name for c in waiting if not c.banner.is_set()]
                say("%s did not start within %g s (--start-timeout)"
                    % (", ".join(late[:6]) + (" and %d more" % (len(late) - 6) if len(late) > 6 else ""),
                       args.start_timeout))
                return False
            time.sleep(0.02)
        return True

    def start_plants(self, ns):
        """Every arm's plant (progress lines from arm 0's only); returns them."""
        args, many = self.args, self.many
        plants = []
        for i, p in enumerate(self.prefixes):
            arm_opts = ["--prefix", p] if many else []
            progress = args.progress if i == 0 else 0  # many arms: progress from arm 0 only
            plant_argv = [self.plant_bin, "--scenario", args.scenario, "--lcm-url", self.urls[i],
                          "--progress", repr(progress)] + arm_opts + self.common + self.auth
            name = arms.key(many, "arm-plant", i)
            self.children[name] = Child(name, ns.exec(self.pin_plant + self.nice + plant_argv),
                                        self.tty, tag=arms.tag(many, i))
            plants.append(self.children[name])
        return plants

    def check_links(self):
        """--hosts: says when a host's link to the switch goes down (and when it is back), naming
        the host and what runs there; the run goes on (the plant holds on its watchdog)."""
        down = self.hosts.link_down()
        roles = {}
        for node, nm in self.where.items():
            roles.setdefault(nm, []).append(node + ("s" if self.many else ""))
        roles.setdefault(self.hosts.names[0], []).append("arm-logger")
        for h, why in sorted(down.items()):
            if h not in self.links_down:
                say("host %s (%s) went away: %s; the nodes there are cut off from the others"
                    % (h, ", ".join(roles.get(h, [])) or "nothing", why))
        for h in sorted(self.links_down):
            if h not in down:
                say("host %s is back: its link is up again" % h)
        self.links_down = down

    def watch(self, plants):
        """Waits for the plants to end; True (having said which) if one failed or another
        process died before. With --hosts, also says when a host's link goes down."""
        failed = False
        next_link_check = time.monotonic()
        while any(pl.running() for pl in plants):
            if self.hosts is not None and time.monotonic() >= next_link_check:
                self.check_links()
                next_link_check = time.monotonic() + self.hosts.link_check_period
            for c in self.children.values():
                if c in plants:
                    if not c.running() and c.proc.returncode != 0:
                        say("%s failed (%s); stopping the rest" % (c.name, describe(c.proc.returncode)))
                        failed = True
                elif not c.running():
                    say("%s died (%s) while the plant was running; stopping the rest"
                        % (c.name, describe(c.proc.returncode)))
                    failed = True
            if failed:
                break
            time.sleep(0.05)
        if not failed:
            for pl in plants:
                if pl.proc.returncode != 0:
                    say("%s failed (%s); stopping the rest" % (pl.name, describe(pl.proc.returncode)))
                    failed = True
        return failed
