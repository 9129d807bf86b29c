#!/usr/bin/env python3
"""Every script test that runs on the wall clock carries the ctest label wallclock.

Reads the registered tests from `ctest --show-only=json-v1` in a build directory. A test whose
command runs a script of this repository (.sh, .mjs, .py), or a script that one sources, that
uses network namespaces, arm-relay, the launcher, realtime nodes or the browser must have the
label wallclock, so that `ctest -L wallclock` (tools/test_busy.sh) runs it. GoogleTest cases
cannot be read this way: their executables get the label in arm_add_test (tests/CMakeLists.txt).
A script that only names such tools (for example runs their --help) says so on a line of its
own, "# wallclock: no (<why>)", and is not flagged.

  usage: check_wallclock_labels.py <build dir> <source dir>
Prints each unlabelled one with the marker found; exit 0 when there is none, 1 otherwise, 2 when
ctest cannot list the tests.
"""
import json
import os
import re
import subprocess
import sys

# What makes a script a wall-clock test, with the reason printed for it.
MARKERS = [
    (re.compile(r"\bip netns\b|launch_test_lib\.sh|safety_lib\.sh|multicast_netns\.sh"),
     "network namespaces"),
    (re.compile(r"arm-relay|arm_relay"), "arm-relay"),
    (re.compile(r"launch/arm-launch|\$launcher\b"), "the launcher"),
    (re.compile(r"clock[: ]+realtime|--clock realtime|'clock: realtime'"), "a realtime node"),
    (re.compile(r"chromium"), "the browser"),
]
NOT_WALLCLOCK = re.compile(r"^# wallclock: no \(.+\)$", re.M)
SOURCED = re.compile(r'^\s*(?:\.|source)\s+"?\$\(dirname "\$0"\)/([^"\s]+)"?', re.M)


def script_text(path, seen):
    """The script and, recursively, the scripts beside it that it sources."""
    if path in seen or not os.path.isfile(path):
        return ""
    seen.add(path)
    with open(path, encoding="utf-8", errors="replace") as f:
        text = f.read()
    for rel in SOURCED.findall(text):
        text += script_text(os.path.join(os.path.dirname(path), rel), seen)
    return text


def main():
    if len(sys.argv) != 3:
        print("usage: check_wallclock_labels.py <build dir> <source dir>", file=sys.stderr)
        return 2
    build, source = (os.path.realpath(p) for p in sys.argv[1:])
    try:
        out = subprocess.run(["ctest", "--test-dir", build, "--show-only=json-v1"],
                             check=True, capture_output=True, text=True).stdout
    except (OSError, subprocess.CalledProcessError) as e:
        print(f"check_wallclock_labels: ctest cannot list the tests of {build}: {e}",
              file=sys.stderr)
        return 2
    tests = json.loads(out).get("tests", [])
    missing, checked = [], 0
    for t in tests:
        labels = next((p["value"] for p in t.get("properties", []) if p["name"] == "LABELS"), [])
        scripts = [a for a in t.get("command", [])
                   if a.startswith(source + os.sep) and a.endswith((".sh", ".mjs", ".py"))
                   and os.path.realpath(a) != os.path.realpath(__file__)]
        if not scripts:
            continue
        checked += 1
        text = "".join(script_text(s, set()) for s in scripts)
        if NOT_WALLCLOCK.search(text):
            continue
        why = [reason for rx, reason in MARKERS if rx.search(text)]
        if why and "wallclock" not in labels:
            missing.append((t["name"], why, os.path.relpath(scripts[0], source)))
    for name, why, script in missing:
        print(f"check_wallclock_labels: test '{name}' ({script}) uses {', '.join(why)} but has "
              f"no label wallclock: add LABELS wallclock to its set_tests_properties")
    print(f"check_wallclock_labels: {checked} script tests read, {len(missing)} unlabelled")
    return 1 if missing else 0


if __name__ == "__main__":
    sys.exit(main())
