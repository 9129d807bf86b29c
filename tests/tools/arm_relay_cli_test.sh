#!/usr/bin/env bash
# arm-relay's command line, without a bus: every bad option, rule and rules file is a one-line
# error naming the option (or the rule and its field) with exit 2; an LCM URL that cannot be
# opened is exit 3; --help is exit 0. No root needed (nothing is opened before the checks but
# for the exit-3 case, whose URL names no LCM provider).
# Wall clock (label wallclock, as every arm-relay test): no relay runs and nothing is timed.
#   usage: arm_relay_cli_test.sh <arm-relay>
set -u
relay=${1:?usage: $0 <arm-relay>}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
passes=0 failures=0
ok() { passes=$((passes + 1)); echo "ok: $*"; }
bad() { failures=$((failures + 1)); echo "FAIL: $*"; }
# expect <exit code> <text the error must contain> <arguments...>
expect() {
  local code=$1 text=$2; shift 2
  local out rc
  out=$("$relay" "$@" 2>&1); rc=$?
  if [ $rc -eq "$code" ] && grep -qF -- "$text" <<<"$out"; then ok "$* -> exit $rc: $out"
  else bad "$*: exit $rc (expected $code), output: $out (expected to contain '$text')"; fi
}
a="udpm://239.255.76.67:7701?ttl=0" b="udpm://239.255.76.67:7702?ttl=0"
expect 0 "--both-ways" --help
expect 2 "--to is required" --from "$a"
expect 2 "--seed" --from "$a" --to "$b" --seed x
expect 2 "--progress" --from "$a" --to "$b" --progress -1
expect 2 "--echo-window" --from "$a" --to "$b" --echo-window 0
expect 2 "--no-such" --from "$a" --to "$b" --no-such
expect 2 "--channel '[': not a valid regex" --from "$a" --to "$b" --channel '['
expect 2 "same URL" --from "$a" --to "$a"
expect 2 "--rule 1 ('X:loss=2'): loss:" --from "$a" --to "$b" --rule 'X:loss=2'
expect 2 "--rule 2 ('Y:jitter=-1'): jitter:" --from "$a" --to "$b" --rule 'X:loss=0.1' --rule 'Y:jitter=-1'
expect 2 "color: unknown field" --from "$a" --to "$b" --rule 'X:color=1'
printf '# rules\nARM_STATE:loss=0.1\nARM_COMMAND:duplicate=1.5\n' >"$tmp/rules.txt"
expect 2 "$tmp/rules.txt:3 ('ARM_COMMAND:duplicate=1.5'): duplicate:" --from "$a" --to "$b" --rules "$tmp/rules.txt"
expect 2 "--rules" --from "$a" --to "$b" --rules "$tmp/missing.txt"
expect 3 "cannot open LCM URL 'nosuch://x' (bus A)" --from "nosuch://x" --to "$b"
expect 2 "--netns-b '/nonexistent/ns': no such network namespace" --from "$a" --to "$a" --netns-b /nonexistent/ns
expect 2 "--netns-a 'nosuch_relay_ns': no such network namespace (/var/run/netns/nosuch_relay_ns)" --from "$a" --to "$b" --netns-a nosuch_relay_ns
echo "$passes passed, $failures failed"
[ $failures -eq 0 ]
