#!/usr/bin/env python3
"""clang-tidy over groups of source files, each group checked as one translation unit.

    tools/tidy_groups.py --build build [--jobs 2] [--max-group 10] [--extra-arg ARG]...
                         [--checks CHECKS] FILE...

Why: most of clang-tidy's time on a file goes to the headers it includes (Eigen, Bullet, fmt,
LCM, the standard library), whose AST every check's matchers walk again for each file. The files
of one source directory (up to --max-group of them) are therefore checked together, with their
include directories and definitions joined: a generated file in <build>/tidy-groups/ #includes
them, so the headers are parsed and walked once per group (the whole project takes less than
half the time it takes file by file). Diagnostics still name the original files and lines; the
header filter of .clang-tidy is widened by exactly the group's own files, so what is reported is
what checking each file alone reports (the one check dropped for groups is
bugprone-suspicious-include, which the #include of a .cpp file would trip).
A declaration that one file of a group repeats from another (a factory declared by hand beside
its definition in a sibling file) is reported as readability-redundant-declaration in a group
but not alone: declare such functions in a header that both files include.

A group that does not compile as one unit (two files define the same name in an anonymous
namespace, or two programs' main()) is split before the file of its first error (or in halves)
and checked again, down to single files, which are checked as they are compiled. Prints each diagnostic once and, last, the files that passed, one per line,
after a line "PASSED"; exits 1 if any diagnostic (warning or error) was found, 2 on bad usage.
Only the Python 3 standard library.
"""
import argparse
import concurrent.futures
import json
import os
import re
import shlex
import shutil
import subprocess
import sys
import threading

DIAG = re.compile(r"^(.+?):(\d+):(\d+): (warning|error): (.*)$")


def split_command(entry):
    """(flags shared by a group, include and define flags, the rest) of a compile command."""
    args = entry["arguments"] if "arguments" in entry else shlex.split(entry["command"])
    src = os.path.realpath(os.path.join(entry["directory"], entry["file"]))
    common, paths, skip = [], [], False
    for i, a in enumerate(args):
        if skip:
            skip = False
            continue
        if a == "-o":
            skip = True
            continue
        if a == "-c" or os.path.realpath(os.path.join(entry["directory"], a)) == src:
            continue
        if a in ("-isystem", "-I", "-D"):
            paths.append(a + " " + args[i + 1])
            skip = True
            continue
        if a.startswith("-I") or a.startswith("-D"):
            paths.append(a)
            continue
        common.append(a)
    return common, paths


def compile_key(entry):
    """Files with equal keys are checked together: one source directory, and the same compiler,
    standard, warnings and optimisation flags. Their include directories and definitions are
    joined for the group (targets of one project differ only there; a clash is a compile error,
    which splits the group). Files of different directories are not mixed: they collide more
    often (two files defining the same name in an anonymous namespace), and each split costs a
    parse of the headers again."""
    common, _ = split_command(entry)
    return os.path.dirname(os.path.realpath(os.path.join(entry["directory"], entry["file"]))), \
        tuple(common)


def chunks(files, size):
    """Splits files into n nearly equal runs of at most `size`."""
    n = max(1, -(-len(files) // size))
    step = -(-len(files) // n)
    return [files[i:i + step] for i in range(0, len(files), step)]


class Tidy:
    def __init__(self, args):
        self.args = args
        self.out = os.path.join(args.build, "tidy-groups")
        self.clang_tidy = shutil.which("clang-tidy")
        if self.clang_tidy is None:
            raise SystemExit("tidy_groups: error: clang-tidy is not installed (tools/setup.sh installs it)")
        with open(os.path.join(args.build, "compile_commands.json")) as f:
            self.db = {os.path.realpath(os.path.join(e["directory"], e["file"])): e for e in json.load(f)}
        self.header_filter = self.config_header_filter()
        self.counter = 0
        self.lock = threading.Lock()

    def config_header_filter(self):
        """HeaderFilterRegex of the .clang-tidy above the build directory (one line, quoted)."""
        d = os.path.realpath(self.args.build)
        while True:
            p = os.path.join(d, ".clang-tidy")
            if os.path.exists(p):
                for line in open(p):
                    m = re.match(r"\s*HeaderFilterRegex:\s*'(.*)'\s*$", line)
                    if m:
                        return m.group(1)
                return ""
            if os.path.dirname(d) == d:
                return ""
            d = os.path.dirname(d)

    def run(self, cmd):
        r = subprocess.run(cmd, capture_output=True, text=True)
        diags = []
        for line in (r.stdout + r.stderr).splitlines():
            m = DIAG.match(line)
            if m:
                diags.append(line)
        return r.returncode, diags

    def check_file(self, path):
        cmd = [self.clang_tidy, "-p", self.args.build, "--quiet"] + \
              (["--checks=" + self.args.checks] if self.args.checks else []) + \
              ["-extra-arg=" + a for a in self.args.extra_arg] + [path]
        _, diags = self.run(cmd)
        return diags

    def check_group(self, files):
        """(diagnostics, None), or (None, two halves) when the group does not compile as one."""
        if len(files) == 1:
            return self.check_file(files[0]), None
        with self.lock:
            self.counter += 1
            n = self.counter
        unity = os.path.join(self.out, "group_%03d.cpp" % n)
        with open(unity, "w") as f:
            f.write("// Generated by tools/tidy_groups.py: one clang-tidy unit for these files.\n")
            for p in files:
                f.write('#include "%s"\n' % p)
        entry = dict(self.db[files[0]])
        common, _ = split_command(entry)
        paths = []
        for p in files:
            for flag in split_command(self.db[p])[1]:
                if flag not in paths:
                    paths.append(flag)
        flags = [x for flag in paths for x in flag.split(" ", 1)]
        args = common[:1] + flags + common[1:] + ["-c", unity]
        db_dir = os.path.join(self.out, "db_%03d" % n)
        os.makedirs(db_dir, exist_ok=True)
        with open(os.path.join(db_dir, "compile_commands.json"), "w") as f:
            json.dump([{"directory": entry["directory"], "file": unity, "arguments": args}], f)
        own = "|".join("^" + re.escape(p) + "$" for p in files)
        header_filter = "(%s)|%s" % (self.header_filter, own) if self.header_filter else own
        cmd = [self.clang_tidy, "-p", db_dir, "--quiet", "--header-filter=" + header_filter,
               "--checks=-bugprone-suspicious-include" + ("," + self.args.checks if self.args.checks else "")] + \
              ["-extra-arg=" + a for a in self.args.extra_arg] + [unity]
        _, diags = self.run(cmd)
        errors = [d for d in diags if "[clang-diagnostic-error" in d]
        if errors:
            # Split before the file the first error is in (a redefinition is reported in the
            # later of the two files); if that is the first file, halve.
            where = os.path.realpath(DIAG.match(errors[0]).group(1))
            cut = files.index(where) if where in files and files.index(where) > 0 else len(files) // 2
            if self.args.verbose:
                print("tidy_groups: %d files do not compile as one unit (%s); split %d + %d"
                      % (len(files), errors[0], cut, len(files) - cut), file=sys.stderr)
            return None, [files[:cut], files[cut:]]
        return diags, None


def main():
    ap = argparse.ArgumentParser(description="clang-tidy over groups of files (see the top of this file)")
    ap.add_argument("--build", required=True, help="build directory with compile_commands.json")
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 1)
    ap.add_argument("--max-group", type=int, default=10, help="files per group at most (default 10)")
    ap.add_argument("--extra-arg", action="append", default=[], help="passed on as clang-tidy -extra-arg")
    ap.add_argument("--checks", default="",
                    help="passed on as clang-tidy --checks (added to .clang-tidy's, e.g. -clang-analyzer-*)")
    ap.add_argument("--verbose", action="store_true", help="say when a group is split")
    ap.add_argument("files", nargs="+")
    args = ap.parse_args()
    if args.jobs < 1 or args.max_group < 1:
        ap.error("--jobs and --max-group must be at least 1")
    tidy = Tidy(args)
    os.makedirs(tidy.out, exist_ok=True)
    groups = {}
    for f in args.files:
        p = os.path.realpath(f)
        if p not in tidy.db:
            print("tidy_groups: error: %s has no compile command in %s/compile_commands.json "
                  "(is it part of a target? re-run cmake)" % (f, args.build), file=sys.stderr)
            return 2
        groups.setdefault(compile_key(tidy.db[p]), []).append(p)
    work = [c for files in groups.values() for c in chunks(sorted(files), args.max_group)]
    work.sort(key=len, reverse=True)  # the largest first, so that the pool ends evenly
    found = {}
    checked = []
    # Halves of a split group go back into the pool, so that both workers stay busy.
    with concurrent.futures.ThreadPoolExecutor(max_workers=args.jobs) as pool:
        pending = {pool.submit(tidy.check_group, files): files for files in work}
        while pending:
            done, _ = concurrent.futures.wait(pending, return_when=concurrent.futures.FIRST_COMPLETED)
            for fut in done:
                files = pending.pop(fut)
                diags, halves = fut.result()
                if halves:
                    for h in halves:
                        pending[pool.submit(tidy.check_group, h)] = h
                    continue
                checked.append(files)
                for d in diags:
                    found.setdefault(d, None)
    bad_files = set()
    for d in found:
        print(d)
        bad_files.add(os.path.realpath(DIAG.match(d).group(1)))
    print("PASSED")
    for files in checked:
        for p in files:
            if p not in bad_files:
                print(p)
    return 1 if found else 0


if __name__ == "__main__":
    sys.exit(main())
