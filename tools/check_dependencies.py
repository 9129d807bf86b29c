#!/usr/bin/env python3
"""The project's dependencies point one way: a file includes only headers of its own part or of
parts below it.

  usage: check_dependencies.py <source dir>

The parts, lowest first (a part may use every part on a lower line):
  messages            the bus contract and the pure plumbing beside it
  model               the robot model library (and the YAML reading every configuration shares)
  config              the scenario file's common part (robot, prefix, clock, events), which every
                      node's --scenario and launch/scenario read
  task                the objectives (sec. 4) that the laws and the planner both evaluate
  plant | controller  the simulated arm; the control laws (siblings: neither uses the other)
  planner             motion planning and the planner's message forms (planner/motion, planner/io)
  nodes               plant/node, controller/node, planner/node (siblings)
  launch/scenario     the scenario file: it holds every node's options (so nodes do not use it)
  launch | tools      scenarios, the in-process runner, the run report; armctl, armlog, the
                      viewer, the relay, ... (siblings)
  tests, bench, examples (these three may also use each other: nothing is built on them)
A header is found by its include path under a part's include/ folder, or by its file name when
it is the only project header of that name (the nodes' and tools' local headers). Generated
message headers (arm_msgs/) and third-party headers are not the project's and are skipped.

EXCEPTIONS below are the uses that still break the direction, each with its reason; a new one
fails, and an exception that no longer occurs fails too (so the list shrinks as they go).
Prints each violation as file:line; exit 0 when there is none, 1 otherwise, 2 on bad usage.
Only the Python 3 standard library.
"""
import os
import re
import sys

# (folder prefix, part, layer); the first prefix that matches a path wins.
PARTS = [
    ("messages/", "messages", 0),
    ("model/", "model", 1),
    ("config/", "config", 1.5),
    ("task/", "task", 2),
    ("plant/node/", "plant/node", 6),
    ("plant/", "plant", 3),
    ("controller/node/", "controller/node", 6),
    ("controller/", "controller", 3),
    ("planner/node/", "planner/node", 6),
    ("planner/", "planner", 5),
    ("launch/scenario/", "launch/scenario", 6.5),
    ("launch/", "launch", 7),
    ("tools/", "tools", 7),
    ("tests/", "tests", 9),
    ("bench/", "bench", 9),
    ("examples/", "examples", 9),
]

# (including file, included part): why the use is there until it goes.
EXCEPTIONS = {
    ("controller/src/conformance_checks.cpp", "plant"):
        "the conformance library runs each law in closed loop with the plant",
    ("controller/include/arm/controller/closed_loop.hpp", "plant"):
        "the closed loop of a law and the plant, which the conformance checks and the tests run",
}
# arm-sim runs the logger's and the viewer's libraries in its own process, the run report reads
# logs with armlog's reader, and arm-logger writes the run's provenance event as arm-sim does:
# these libraries live in tools/ and launch/sim/ but belong in a part below both.
for _f, _why in [
        ("launch/sim/arm_sim_main.cpp", "arm-sim runs the viewer's bridge and the logger in-process"),
        ("launch/sim/provenance.hpp", "the provenance event is written into the logger's log"),
        ("launch/sim/run_report.cpp", "the run report reads the log with armlog's reader")]:
    EXCEPTIONS[(_f, "tools")] = _why
EXCEPTIONS[("tools/arm_logger/main.cpp", "launch")] = "arm-logger writes the provenance event"

LEAVES = {"tests", "bench", "examples"}
INCLUDE = re.compile(r'^\s*#\s*include\s+"([^"]+)"')
SKIP_DIRS = {".git", "node_modules"}


def part_of(path):
    for prefix, part, layer in PARTS:
        if path.startswith(prefix):
            return part, layer
    return None, None


def project_files(root):
    for dirpath, dirnames, filenames in os.walk(root):
        rel = os.path.relpath(dirpath, root)
        dirnames[:] = [d for d in dirnames if d not in SKIP_DIRS and not d.startswith("build")
                       and not (rel == "." and d.startswith("."))]
        for name in filenames:
            if name.endswith((".cpp", ".hpp", ".h")):
                yield os.path.normpath(os.path.join(rel, name))


def main(argv):
    if len(argv) != 2 or not os.path.isdir(argv[1]):
        print(__doc__.strip().splitlines()[3].strip(), file=sys.stderr)
        return 2
    root = argv[1]
    files = [f for f in project_files(root) if part_of(f)[0]]
    by_include, by_name = {}, {}
    for f in files:
        if "/include/" in f:
            by_include[f.split("/include/", 1)[1]] = f
        if f.endswith((".hpp", ".h")):
            by_name.setdefault(os.path.basename(f), []).append(f)
    violations, seen = [], set()
    for f in sorted(files):
        part, layer = part_of(f)
        with open(os.path.join(root, f), encoding="utf-8", errors="replace") as src:
            for lineno, line in enumerate(src, 1):
                m = INCLUDE.match(line)
                if not m:
                    continue
                name = m.group(1)
                header = by_include.get(name)
                if header is None:
                    local = os.path.normpath(os.path.join(os.path.dirname(f), name))
                    if local in by_name.get(os.path.basename(name), []):
                        header = local
                    elif len(by_name.get(os.path.basename(name), [])) == 1:
                        header = by_name[os.path.basename(name)][0]
                if header is None:
                    continue
                used, used_layer = part_of(header)
                if used == part or used is None:
                    continue
                if used_layer < layer or (used_layer == layer and part in LEAVES):
                    continue
                if (f, used) in EXCEPTIONS:
                    seen.add((f, used))
                    continue
                violations.append(f"{f}:{lineno}: {part} (layer {layer}) includes {name} of "
                                  f"{used} (layer {used_layer}): dependencies point to lower parts")
    for (f, used), why in sorted(EXCEPTIONS.items()):
        if (f, used) not in seen:
            violations.append(f"{f}: listed as an exception ({why}) but no longer includes "
                              f"{used}: remove it from EXCEPTIONS")
    for v in violations:
        print(v)
    print(f"check_dependencies: {len(files)} files, {len(violations)} violations, "
          f"{len(seen)} listed exceptions")
    return 1 if violations else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
