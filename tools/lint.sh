#!/usr/bin/env bash
# Style and static checks, run by ctest (tests lint_clang_format, lint_clang_tidy).
#   tools/lint.sh format <source dir>              clang-format --dry-run --Werror on our C++
#   tools/lint.sh tidy <source dir> <build dir>    clang-tidy (.clang-tidy at the root) on the
#                                                  libraries', nodes' and tools' sources
# The static analyzer (clang-analyzer-*) is off by default: it costs about a third of
# clang-tidy's time, which CI spends on the sanitized build instead (the sanitizers check the
# analyzer's kind of error, memory and undefined behaviour, on every path the tests run).
# ARM_TIDY_ANALYZER=1 runs it in its shallow mode (it inlines fewer callees, which makes the node
# files three times cheaper to check); ARM_TIDY_DEEP=1 in its default deep mode (much slower).
# Run one of them before a release.
set -euo pipefail
mode="$1"; root=$(cd "$2" && pwd)
cd "$root"
# Files matching git pathspecs (tracked and untracked-but-not-ignored); outside a git checkout
# (an exported tree), the same patterns through find.
sources() {
  if git rev-parse --git-dir >/dev/null 2>&1; then
    git ls-files --cached --others --exclude-standard -- "$@"
  else
    local p dir name
    for p in "$@"; do
      dir=${p%%/*}; name=${p##*/}
      [ -d "$dir" ] && find "$dir" -type f -path "$p" -name "$name"
    done
  fi
}
case "$mode" in
  format)
    mapfile -t files < <(sources 'model/*.[ch]pp' 'config/*.[ch]pp' 'plant/*.[ch]pp' 'controller/*.[ch]pp' 'planner/*.[ch]pp' 'launch/*.[ch]pp' 'tools/*.[ch]pp' 'tests/*.[ch]pp' 'bench/*.[ch]pp' 'messages/*.[ch]pp')
    clang-format --dry-run --Werror "${files[@]}"
    echo "clang-format: ${#files[@]} files clean"
    ;;
  tidy)
    build="$3"
    mapfile -t files < <(sources 'model/src/*.cpp' 'model/bullet/src/*.cpp' 'config/src/*.cpp' 'plant/src/*.cpp' 'plant/node/*.cpp' 'controller/src/*.cpp' 'controller/node/*.cpp' 'planner/*/src/*.cpp' 'planner/node/*.cpp' 'launch/*.cpp' 'messages/src/*.cpp' 'tools/*.cpp')
    # clang-tidy is slow on Eigen-heavy files; skip files whose text and flags are unchanged since
    # they last passed (a cache in the build directory), so only a fresh build checks them all.
    cache="$build/clang-tidy-passed"; mkdir -p "$cache"
    mode_args=(--checks=-clang-analyzer-*)
    mode=off
    if [ "${ARM_TIDY_ANALYZER:-0}" = 1 ]; then
      mode_args=(-extra-arg=-Xclang -extra-arg=-analyzer-config -extra-arg=-Xclang -extra-arg=mode=shallow)
      mode=shallow
    fi
    if [ "${ARM_TIDY_DEEP:-0}" = 1 ]; then mode_args=(); mode=deep; fi
    todo=()
    for f in "${files[@]}"; do
      key=$( (cat "$f" .clang-tidy "$build/compile_commands.json"; echo "$mode") | sha1sum | cut -c1-40)
      [ -f "$cache/$key" ] || todo+=("$f")
    done
    if [ ${#todo[@]} -gt 0 ]; then
      echo "clang-tidy: checking ${#todo[@]} of ${#files[@]} files (analyzer: $mode mode)"
      # The files of one source directory are checked as one translation unit
      # (tools/tidy_groups.py: the headers are parsed and walked once per group, not per file).
      python3 "$root/tools/tidy_groups.py" --build "$build" --jobs "$(nproc)" \
        "${mode_args[@]/#-extra-arg=/--extra-arg=}" "${todo[@]}" >"$build/clang-tidy.log" 2>&1 || {
        sed -n '/^PASSED$/q;p' "$build/clang-tidy.log" | sort -u; exit 1; }
      for f in "${todo[@]}"; do
        key=$( (cat "$f" .clang-tidy "$build/compile_commands.json"; echo "$mode") | sha1sum | cut -c1-40)
        touch "$cache/$key"
      done
    fi
    echo "clang-tidy: ${#files[@]} files clean"
    ;;
  *) echo "usage: tools/lint.sh format|tidy <source dir> [build dir]" >&2; exit 2 ;;
esac
