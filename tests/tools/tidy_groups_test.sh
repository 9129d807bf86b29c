#!/usr/bin/env bash
# tools/tidy_groups.py on a tiny project of its own (no heavy headers, a few seconds): three files
# checked as one group; two of them define the same name in an anonymous namespace, so the group
# does not compile as one unit and must be split; one has a `p == 0` that modernize-use-nullptr
# flags. The diagnostic must name the original file and line, the run must exit 1, and the clean
# files must be listed as passed; with the probe removed the run exits 0. Skips (77) without
# clang-tidy.
#   usage: tidy_groups_test.sh <source dir>
set -u
src=${1:?usage: $0 <source dir>}
command -v clang-tidy >/dev/null 2>&1 || { echo "SKIP: clang-tidy is not installed"; exit 77; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0
bad() { echo "FAIL: $*"; fail=1; }
mkdir -p "$tmp/proj/lib" "$tmp/proj/build"
printf 'Checks: "-*,modernize-use-nullptr"\nWarningsAsErrors: "*"\nHeaderFilterRegex: '"'"'lib/.*'"'"'\n' >"$tmp/proj/.clang-tidy"
cat >"$tmp/proj/lib/a.cpp" <<'CPP'
namespace { int helper() { return 1; } }
int a_value() { return helper(); }
CPP
cat >"$tmp/proj/lib/b.cpp" <<'CPP'
namespace { int helper() { return 2; } }
int b_value() { return helper(); }
CPP
cat >"$tmp/proj/lib/c.cpp" <<'CPP'
int c_probe(int* p) {
  if (p == 0) return 1;
  return 0;
}
CPP
python3 - "$tmp/proj" <<'PY'
import json, sys
root = sys.argv[1]
json.dump([{"directory": root + "/build", "file": root + "/lib/" + f,
            "command": "c++ -std=c++20 -Wall -o %s.o -c %s/lib/%s" % (f, root, f)}
           for f in ("a.cpp", "b.cpp", "c.cpp")], open(root + "/build/compile_commands.json", "w"))
PY
run() { python3 "$src/tools/tidy_groups.py" --verbose --build "$tmp/proj/build" --jobs 2 \
  "$tmp/proj/lib/a.cpp" "$tmp/proj/lib/b.cpp" "$tmp/proj/lib/c.cpp" >"$tmp/out" 2>"$tmp/err"; }
run; rc=$?
[ $rc -eq 1 ] || bad "exit $rc with a planted warning, expected 1"
grep -q "lib/c.cpp:2:12: error: use nullptr \[modernize-use-nullptr" "$tmp/out" ||
  bad "the planted warning is not reported at lib/c.cpp:2:12"
grep -q "do not compile as one unit" "$tmp/err" || bad "the colliding files were not split"
sed -n '/^PASSED$/,$p' "$tmp/out" | grep -q "lib/a.cpp" || bad "a.cpp is not listed as passed"
sed -n '/^PASSED$/,$p' "$tmp/out" | grep -q "lib/b.cpp" || bad "b.cpp is not listed as passed"
sed -n '/^PASSED$/,$p' "$tmp/out" | grep -q "lib/c.cpp" && bad "c.cpp is listed as passed"
grep -q "redefinition" "$tmp/out" && bad "the split group's compile error leaked into the report"
sed -i 's/p == 0/p == nullptr/' "$tmp/proj/lib/c.cpp"
run; rc=$?
[ $rc -eq 0 ] || { bad "exit $rc on clean files, expected 0"; cat "$tmp/out" "$tmp/err"; }
[ $fail -eq 0 ] && echo "ok: tidy_groups reports the planted warning at its line, splits colliding files, passes clean ones"
exit $fail
