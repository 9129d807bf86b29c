#!/usr/bin/env bash
# tools/check_dependencies.py on a copy of the sources: clean as they are; a model file that
# includes a plant header is reported at its file and line; an exception whose include is gone
# is reported as stale. (Exact checks: the script counts includes, it measures nothing.)
#   usage: check_dependencies_test.sh <source dir>
set -u
src=${1:?usage: $0 <source dir>}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0
(cd "$src" && git ls-files --cached --others --exclude-standard -- '*.cpp' '*.hpp' '*.h' 2>/dev/null ||
  find . -name '*.[ch]pp' -not -path './build*') | while read -r f; do
  mkdir -p "$tmp/$(dirname "$f")" && cp "$src/$f" "$tmp/$f"
done
check() { python3 "$src/tools/check_dependencies.py" "$tmp" >"$tmp.out" 2>&1; echo $?; }
[ "$(check)" = 0 ] || { echo "FAIL: the copy is not clean:"; cat "$tmp.out"; fail=1; }
printf '#include "arm/plant/plant.hpp"\n' >"$tmp/model/src/dependency_probe.cpp"
if [ "$(check)" = 1 ] && grep -q '^model/src/dependency_probe.cpp:1: model .* includes arm/plant/plant.hpp of plant' "$tmp.out"; then
  echo "ok: a model file that includes a plant header is reported"
else
  echo "FAIL: the upward include was not reported:"; cat "$tmp.out"; fail=1
fi
rm "$tmp/model/src/dependency_probe.cpp"
sed -i '/#include "arm\/plant\/plant.hpp"/d' "$tmp/controller/src/conformance_checks.cpp"
if [ "$(check)" = 1 ] && grep -q '^controller/src/conformance_checks.cpp: listed as an exception' "$tmp.out"; then
  echo "ok: an exception that no longer occurs is reported"
else
  echo "FAIL: the stale exception was not reported:"; cat "$tmp.out"; fail=1
fi
rm -f "$tmp.out"
[ "$fail" -eq 0 ] && echo PASS || echo FAILED
exit "$fail"
