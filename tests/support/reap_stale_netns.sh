# Sourced by the namespace helpers and by tools/test.sh: removes the network namespaces that a
# killed test left behind. ctest ends a test that exceeds its timeout with SIGKILL, so the
# test's EXIT trap never deletes its namespaces. Every test names its namespaces "arm..." with
# the process id of the script (or launcher) that owns them ($$); a namespace is stale when
# none of the numbers of two or more digits in its name is a running process. Processes left
# inside a stale namespace are killed first. Prints one line per namespace removed.
#   reap_stale_netns
reap_stale_netns() {
  local ns pid alive numbers
  command -v ip >/dev/null 2>&1 || return 0
  for ns in $(ip netns list 2>/dev/null | awk '$1 ~ /^arm/ {print $1}'); do
    numbers=$(grep -oE '[0-9]{2,}' <<<"$ns")
    [ -n "$numbers" ] || continue
    alive=0
    for pid in $numbers; do
      [ -d "/proc/$pid" ] && { alive=1; break; }
    done
    [ "$alive" -eq 0 ] || continue
    for pid in $(ip netns pids "$ns" 2>/dev/null); do kill -9 "$pid" 2>/dev/null; done
    ip netns del "$ns" 2>/dev/null && echo "reap_stale_netns: removed $ns (its owner is gone)"
  done
  return 0
}
