"""Starting and stopping the programs: a child process with its stderr echoed, the signals that
stop the launcher, the wait for a program's start banner and the ordered stop at a run's end."""
import re
import signal
import subprocess
import sys
import threading
import time


class Stop(Exception):
    """SIGINT or SIGTERM arrived."""


def say(msg):
    print("arm-launch: " + msg, file=sys.stderr, flush=True)


def on_signal(signum, _frame):
    raise Stop(signal.Signals(signum).name)


def catch_signals():
    """SIGINT and SIGTERM raise Stop in the launcher."""
    signal.signal(signal.SIGINT, on_signal)
    signal.signal(signal.SIGTERM, on_signal)


class Child:
    """A started program; its stderr is read by a thread, echoed, and kept."""

    def __init__(self, name, argv, progress_tty, echo=True, tag=""):
        self.name = name
        self.echo = echo
        self.tag = tag  # put before every echoed line (--arms: "[arm 3] ")
        self.argv = argv
        self.lines = []
        self.banner = threading.Event()
        self.progress_tty = progress_tty
        # A new session: Ctrl-C reaches only the launcher, which stops the children in order.
        self.proc = subprocess.Popen(argv, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                                     start_new_session=True, text=True, bufsize=1)
        self.thread = threading.Thread(target=self._read, daemon=True)
        self.thread.start()

    def _read(self):
        for line in self.proc.stderr:
            line = line.rstrip("\n")
            self.lines.append(line)
            if ": progress:" in line:
                if self.progress_tty:
                    sys.stderr.write("\r\033[K" + line)
                    sys.stderr.flush()
                    continue
            elif self.progress_tty and self.echo:
                sys.stderr.write("\r\033[K")
            if self.echo:
                print(self.tag + line, file=sys.stderr, flush=True)
            # start banner: ready
            if " session " in line or line.startswith(("arm-relay: udpm", "arm-logger: recording")):
                self.banner.set()

    def running(self):
        return self.proc.poll() is None

    def stop(self, sig=signal.SIGTERM, wait=5.0):
        """Signal, wait, then kill; returns the exit status."""
        if self.proc.poll() is None:
            try:
                self.proc.send_signal(sig)
            except ProcessLookupError:
                pass
            try:
                self.proc.wait(timeout=wait)
            except subprocess.TimeoutExpired:
                say("%s did not stop %.0f s after %s; killing it" % (self.name, wait, sig.name))
                self.proc.kill()
                self.proc.wait()
        self.thread.join(timeout=2.0)
        return self.proc.returncode


def describe(rc):
    if rc is None:
        return "still running"
    if rc < 0:
        return "killed by %s" % signal.Signals(-rc).name
    return "exit status %d" % rc



def wait_started(child, timeout):
    """Waits for a child's start banner: False (having said why) if it died or took longer than
    timeout [s]."""
    deadline = time.monotonic() + timeout
    while not child.banner.is_set():
        if not child.running():
            say("%s died at start (%s): %s" % (child.name, describe(child.proc.returncode),
                                               " ".join(child.lines[-3:])))
            return False
        if time.monotonic() > deadline:
            say("%s did not start within %g s" % (child.name, timeout))
            return False
        time.sleep(0.02)
    return True


def viewer_started(child, args, log):
    """Waits for the viewer's banner and prints the page's address."""
    deadline = time.monotonic() + args.start_timeout
    while time.monotonic() < deadline and child.running():
        for line in list(child.lines):
            m = re.search(r"arm-viewer: (http://127\.0\.0\.1:\d+/)", line)
            if m:
                say("viewer: open %s in a browser on this host (after the run: %s --log %s)"
                    % (m.group(1), "arm-viewer", log))
                return True
        time.sleep(0.02)
    say("the viewer did not start within %g s" % args.start_timeout)
    return False




def stop_in_order(children):
    """Stops every child, the plant(s) first (their last state reaches the log), then the
    controllers, the planners, the relays, the viewer, the arm directory and the logger last;
    returns each one's exit status by name. Prints the logger's closing lines."""
    results = {}
    order = [n for n in children if n.startswith("arm-plant")] + \
            [n for n in children if n.startswith("arm-controller")] + \
            [n for n in children if n.startswith("arm-planner")]
    relays = [n for n in children if n.startswith("arm-relay")]
    # Signal a whole group at once, then wait for each: with many arms one by one would take long.
    for group in ("arm-plant", "arm-controller", "arm-planner"):
        for nm in order:
            if nm.startswith(group) and children[nm].running():
                try:
                    children[nm].proc.send_signal(signal.SIGTERM)
                except ProcessLookupError:
                    pass
        for nm in order:
            if nm.startswith(group):
                results[nm] = children[nm].stop(signal.SIGTERM)
    for nm, sig in ([(r, signal.SIGTERM) for r in relays] +
                    [("arm-viewer", signal.SIGTERM), ("arm-directory", signal.SIGTERM),
                     ("arm-logger", signal.SIGINT)]):
        if nm in children:
            results[nm] = children[nm].stop(sig)
    if "arm-logger" in children:
        for line in children["arm-logger"].lines:
            if line.startswith("arm-logger: wrote") or line.startswith("arm-logger: error"):
                say(re.sub(r"^arm-logger: ", "logger: ", line))
    return results
