#!/usr/bin/env python3
"""bench/merge_results.py: a run of some groups replaces their sections and keeps the others'.

    merge_results_test.py <source dir>

Writes files in a temporary directory only. Exact string checks: the merge copies text, it
computes nothing, so there is nothing to tolerate.
"""
import os
import subprocess
import sys
import tempfile

src = sys.argv[1]
tool = os.path.join(src, "bench", "merge_results.py")
failures = []


def merge(results, meta, *groups):
    return subprocess.run([sys.executable, tool, results, meta, *groups],
                          capture_output=True, text=True)


with tempfile.TemporaryDirectory() as d:
    results, meta = os.path.join(d, "RESULTS.md"), os.path.join(d, "meta")
    # A file of the layout before sections: one run of the plant group.
    with open(results, "w") as f:
        f.write("# Benchmark results\n\nWritten by `bench/run.sh` on day 1; exit status 0.\n\n"
                "- selected: plant\n\n```\nplant figures of day 1\n```\n")
    with open(meta, "w") as f:
        f.write("Run on day 2.\n")
    outputs = {}
    for g, text in [("arms", "arms figures of day 2\n## not a heading, inside the output"),
                    ("model", "model figures of day 2")]:
        outputs[g] = os.path.join(d, g + ".out")
        with open(outputs[g], "w") as f:
            f.write(text + "\n")
    r = merge(results, meta, f"arms={outputs['arms']}:0", f"model={outputs['model']}:1")
    text = open(results).read()
    if r.returncode != 0:
        failures.append(f"merge exited {r.returncode}: {r.stderr}")
    for want in ["plant figures of day 1", "arms figures of day 2", "model figures of day 2",
                 "## model\n", "## plant\n", "## arms\n", "- exit status: 1"]:
        if want not in text:
            failures.append(f"missing after the first merge: {want!r}")
    if not text.index("## model") < text.index("## plant") < text.index("## arms"):
        failures.append("sections are not in the groups' order (model, plant, ..., arms)")
    # A second run of arms replaces arms only; the heading-like line inside a code block stays
    # part of the first arms section and goes with it.
    with open(outputs["arms"], "w") as f:
        f.write("arms figures of day 3\n")
    r = merge(results, meta, f"arms={outputs['arms']}:0")
    text = open(results).read()
    if "arms figures of day 2" in text or "not a heading" in text:
        failures.append("the older arms section was not replaced")
    for want in ["arms figures of day 3", "plant figures of day 1", "model figures of day 2"]:
        if want not in text:
            failures.append(f"missing after the second merge: {want!r}")
    if text.count("## arms\n") != 1:
        failures.append("more than one arms section")
    # A section that held several groups (an old run of model,plant) is superseded by a run of
    # one of them: its figures are older than the new ones.
    with open(results, "w") as f:
        f.write("# Benchmark results\n\nWritten on day 1.\n\n- selected: model,plant\n\n"
                "```\nmodel and plant figures of day 1\n```\n")
    merge(results, meta, f"plant={outputs['model']}:0")
    text = open(results).read()
    if "figures of day 1" in text or "## plant\n" not in text:
        failures.append("a run of plant did not supersede the section of model,plant")
    if merge(results, meta, f"nosuchgroup={outputs['arms']}:0").returncode != 2:
        failures.append("an unknown group was not refused with exit 2")

for f in failures:
    print("FAIL:", f)
print("merge_results_test:", "FAILED" if failures else "passed")
sys.exit(1 if failures else 0)
