# shellcheck shell=bash
# Sourced by the launcher's tests in network namespaces (launch_scenarios_netns_test.sh,
# launch_hosts_*, launch_arms_*): the two arguments, the skip rules (exit 77 without root, ip,
# python3 or network namespaces), a scratch directory, pass/fail counters, and a
# cleanup on exit that stops $launch_pid (if the test set it) and deletes every namespace whose
# name starts with $base, also on failure or Ctrl-C.
#   usage (in a test):  . "$(dirname "$0")/launch_test_lib.sh" "$@" <namespace base>
# Defines: src build tmp base launcher launch_pid passes failures; ok bad ours ns_gone.
set -u
src=${1:?usage: $0 <source dir> <build dir>}
build=${2:?usage: $0 <source dir> <build dir>}
base=${3:?launch_test_lib.sh needs the namespace base name}
skip() { echo "SKIP: $*"; exit 77; }
[ "$(id -u)" -eq 0 ] || skip "not running as root (network namespaces need it)"
command -v ip >/dev/null 2>&1 || skip "'ip' (iproute2) is not installed"
command -v python3 >/dev/null 2>&1 || skip "python3 is not installed (the launcher needs it)"
# shellcheck source=../support/reap_stale_netns.sh
. "$(dirname "${BASH_SOURCE[0]}")/../support/reap_stale_netns.sh"
reap_stale_netns
ip netns add "${base}_probe" 2>/dev/null || skip "ip netns add is refused here"
ip netns del "${base}_probe"

tmp=$(mktemp -d)
launch_pid=""
cleanup() {
  [ -n "$launch_pid" ] && kill -TERM "$launch_pid" 2>/dev/null && wait "$launch_pid" 2>/dev/null
  for ns in $(ip netns list | awk '{print $1}' | grep "^$base" || true); do ip netns del "$ns"; done
  rm -rf "$tmp"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

launcher="$src/launch/arm-launch"
passes=0 failures=0
ok() { passes=$((passes + 1)); echo "ok: $*"; }
bad() { failures=$((failures + 1)); echo "FAIL: $*"; }
ours() { ip netns list | awk '{print $1}' | grep "^$base" || true; }
ns_gone() { ! ip netns list | awk '{print $1}' | grep -qx "$1"; }
