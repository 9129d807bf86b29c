#!/usr/bin/env python3
"""Writes bench/RESULTS.md: one section per benchmark group, each from the latest run of it.

    bench/merge_results.py RESULTS META GROUP=OUTPUT:STATUS ...

bench/run.sh calls it at its end. RESULTS is the file to update; META a file whose lines (the
date, the machine, the compiler, the load average) head every section this run writes; each
GROUP=OUTPUT:STATUS names a group this run measured, the file holding what it printed, and its
exit status. The sections of groups this run did not select are kept as they were, so a run of
one group (bench/run.sh --only arms) does not drop the others' latest figures. A file written
before there were sections becomes the section of the groups its "- selected:" line names.
Only the Python 3 standard library.
"""
import re
import sys

ORDER = ["model", "plant", "planner", "bus", "hosts", "fleet", "arms"]
TITLE = "# Benchmark results"
INTRO = (
    "Written by `bench/run.sh`: one section per benchmark group, each from the latest run that\n"
    "selected it (`bench/run.sh --only GROUP` replaces that group's section only), headed by its\n"
    "date, the machine and the load average at its end. Timings of different sections come from\n"
    "different runs; compare figures within one section.\n"
)


def read_sections(text):
    """{group key: section body} of an existing file (both layouts)."""
    sections, key, body, fence = {}, None, [], False
    lines = text.splitlines(keepends=True)
    if not any(line.startswith("## ") for line in lines):
        m = re.search(r"^- selected: ([^\n(]+)", text, re.M)
        if not m or "all groups" in m.group(1):
            return sections
        start = next((i for i, line in enumerate(lines) if line.startswith("Written by")), 0)
        sections[m.group(1).strip()] = "".join(lines[start:]).strip() + "\n"
        return sections
    for line in lines:
        if line.startswith("```"):
            fence = not fence
        if not fence and line.startswith("## "):
            if key:
                sections[key] = "".join(body).strip() + "\n"
            key, body = line[3:].strip(), []
        elif key:
            body.append(line)
    if key:
        sections[key] = "".join(body).strip() + "\n"
    return sections


def order_key(key):
    first = key.split(",")[0].strip()
    return (ORDER.index(first) if first in ORDER else len(ORDER), key)


def main(argv):
    if len(argv) < 3:
        print(__doc__.strip().splitlines()[2].strip(), file=sys.stderr)
        return 2
    results, meta = argv[1], argv[2]
    try:
        with open(results, encoding="utf-8") as f:
            sections = read_sections(f.read())
    except FileNotFoundError:
        sections = {}
    with open(meta, encoding="utf-8") as f:
        header = f.read().strip()
    for spec in argv[3:]:
        group, _, rest = spec.partition("=")
        output, _, status = rest.rpartition(":")
        if group not in ORDER or not output:
            print(f"merge_results: bad argument '{spec}' (GROUP=OUTPUT:STATUS)", file=sys.stderr)
            return 2
        with open(output, encoding="utf-8", errors="replace") as f:
            printed = f.read().rstrip("\n")
        # A group this run measured supersedes an older section that held it among others.
        for key in [k for k in sections if group in [g.strip() for g in k.split(",")]]:
            del sections[key]
        sections[group] = f"{header}\n- exit status: {status}\n\n```\n{printed}\n```\n"
    with open(results, "w", encoding="utf-8") as f:
        f.write(f"{TITLE}\n\n{INTRO}")
        for key in sorted(sections, key=order_key):
            f.write(f"\n## {key}\n\n{sections[key]}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
