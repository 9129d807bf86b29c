#!/usr/bin/env bash
# a reference trajectory of several megabytes (the Panda, ~21,000 knots, 3.8 MB,
# 58 LCM datagrams) crosses the bus whole, and under datagram loss the planner's versioned re-send
# makes the controller end on the newest version. arm-plant and arm-planner in namespace A,
# arm-controller in B, arm-relay between them both ways (tests/safety/safety_lib.sh); every
# process asks for an 8 MiB receive buffer (recv_buf_size; net.core.rmem_max = 4 MiB here, which
# Linux doubles: a message must fit whole while the reader catches up).
#   clean: no loss. One plan; the controller's side logs its ARM_REFERENCE copies, which must be
#     byte-identical to the planner side's (large_trajectory_check), whole (they decode, >= 20,000
#     knots), and accepted (the controller's status names the version).
#   lossy: datagram_loss=0.05 on ARM_REFERENCE (seed 12): each of a message's 58 datagrams is
#     lost with probability 5 %, so a copy arrives with probability 0.95^58 = 5.1 %. Three plans
#     (versions 0, 1, 2 of trajectory 1, 4 s apart: to the + pose, to the - pose, to the pose r);
#     the planner re-sends the one in force every 0.1 s. The controller's last status must
#     name the planner's last version, a whole 2.1 s move of >= 20,000 knots; the test prints how
#     many copies that took. The decisions are reproducible random (tools/arm_relay/fault_model.hpp): with
#     seed 12 the copies that get through are numbers 4, 13, 31, 185, 194, 208, 278, ... of the
#     channel (0-based), whatever the timing. The versions go out at about copies 0, 40 and 80
#     (not earlier than 4 s and 8 s: the sleeps run from armctl's answers; a re-send can only
#     come late), so version 0 arrives with copy 4, version 1 never (no copy from 32 to 184 gets
#     through: a lost version is superseded) and version 2 with copy 185, ~10.5 s after it was
#     published. Version 2 asks for r (base joint at 0, joint 3 turned by 1.1 rad): joint 3's
#     1.1 rad is the largest move from the + pose and from the - pose alike, so version 2 is the
#     same 2.1 s, 58-datagram move whether or not version 1 arrived (it does when a busy machine
#     stretches the schedule: the sleeps run from armctl's answers, which can be lost and then
#     wait out armctl's timeout, or the planner's re-sends come late). The wait allows 25 s. Without the re-send (arm-planner
#     --resend-period 0) the run fails: the three versions are then the channel's copies 0, 1
#     and 2, all lost, and the controller ends on none of them.
#     Why 4 s apart: the controller starts a trajectory at the first state after it receives it,
#     and the planner splices a new plan into one still in force (planner_core.cpp, plan_motion).
#     Requests 2.5 s apart can find version 1 still running (it can arrive as late as copy 31,
#     then runs 2.1 s): version 2 is then spliced onto it, twice as long (116 datagrams, a copy
#     arrives with probability 0.26 %), and may not arrive within the 25 s. At 4 s each request
#     comes well after the previous move's end.
# Wall clock (labels safety, wallclock): the loss decisions are reproducible random per copy, not per time, and
# the checks are on versions and bytes; only the 25 s wait is a time, a bound on a hang.
#   usage: large_trajectory_resend_under_datagram_loss_test.sh <build dir>
# shellcheck source=safety_lib.sh
. "$(dirname "$0")/safety_lib.sh" "${1:?usage: $0 <build dir>}" bigmsg

planner_bin="$safety_build/planner/node/arm-planner"
armctl_bin="$safety_build/tools/armctl/armctl"
big_check="$safety_build/tests/safety/large_trajectory_check"
for b in "$planner_bin" "$armctl_bin" "$big_check"; do
  [ -x "$b" ] || { echo "FAIL: $b is not built"; exit 1; }
done
scenario="$safety_dir/large_trajectory_panda.yaml"
prefix=panda
url="$url&recv_buf_size=8388608"
resend=0.1
seed=12
goal_plus=0.55,-0.785,0,-2.356,0,1.571,0.785
goal_minus=-0.55,-0.785,0,-2.356,0,1.571,0.785
goal_r=0,-0.785,1.1,-2.356,0,1.571,0.785

start_planner() {  # in namespace A
  ip netns exec "$ns_a" "${node_prio[@]}" "$planner_bin" --scenario "$scenario" --lcm-url "$url" 2>"$tmp/planner.err" &
  last_pid=$!; safety_pids+=("$last_pid")
  wait_for "$tmp/planner.err" " session " "arm-planner"
}
log_side() {  # log_side <a|b> <file> <channel regex>
  local ns=$ns_a
  [ "$1" = b ] && ns=$ns_b
  ip netns exec "$ns" "${witness_prio[@]}" "$logger_bin" -f --lcm-url "$url" --channel "$3" "$2" 2>"$2.err" &
  last_pid=$!; safety_pids+=("$last_pid")
  wait_for "$2.err" "^arm-logger: recording" "arm-logger ($1)"
}
goal() {  # goal <q>: a plan request to arm-planner, from namespace A
  ip netns exec "$ns_a" "$armctl_bin" --lcm-url "$url" --prefix "$prefix" --timeout 3 goal --joint "$1" \
    --method RRTConnect --time-limit 5 2>&1
}
# wait_version <log> <version> <seconds>: until the controller's status names that version. The
# log is a status-only one (CONTROLLER_STATUS, kilobytes): polling the side's full log, which
# grows by the 3.8 MB copies at 10 Hz, took one poll tens of seconds on a busy machine (the
# clean phase's hand-over was seen after 63 s, and the test timed out).
wait_version() {
  local end=$(( $(date +%s) + $3 ))
  while [ "$(date +%s)" -lt "$end" ]; do
    "$big_check" --prefix "$prefix" --received "$1" >"$tmp/poll.out" 2>/dev/null
    [ "$(sed -n 's/^final_status_version=//p' "$tmp/poll.out")" = "$2" ] && return 0
    sleep 0.5
  done
  return 1
}
run_nodes() {  # run_nodes <name> <relay options...>
  local name=$1; shift
  start_relay "$name" --both-ways "$@"; relay=$last_pid
  start_controller "$name.ctl"; ctl=$last_pid
  start_plant "$name.plant"; plant=$last_pid
  start_planner; planner=$last_pid
}
stop_nodes() {
  stop_pid "$planner"; stop_pid "$plant"; stop_pid "$ctl"; stop_pid "$relay"
}

# ---- clean: byte-identical --------------------------------------------------------------------
log_side a "$tmp/clean.a.lcm" "$prefix/(ARM_REFERENCE|PLAN_STATUS)"; la=$last_pid
log_side b "$tmp/clean.b.lcm" "$prefix/(ARM_REFERENCE|CONTROLLER_STATUS|REFUSAL|ARM_STATE|ARM_COMMAND)"; lb=$last_pid
log_side b "$tmp/clean.status.lcm" "$prefix/CONTROLLER_STATUS"; lst=$last_pid
run_nodes clean
t0=$(date +%s%N)
# armctl's answer can be lost (see the lossy phase); the plan is checked from the planner's log.
if out=$(goal "$goal_plus"); then ok "clean: plan answered: $out"; else
  echo "  note: armctl saw no answer ($out); the planner side's log is checked below"; fi
# (the planner's versions of trajectory 1 count from 0)
wait_version "$tmp/clean.status.lcm" 0 10 && ok "clean: the controller follows version 0 $(( ($(date +%s%N) - t0) / 1000000 )) ms after the request" ||
  bad "clean: the controller never named version 0"
sleep 0.5  # a few re-sends
stop_nodes; stop_logger "$la"; stop_logger "$lb"; stop_logger "$lst"
"$big_check" --prefix "$prefix" --sent "$tmp/clean.a.lcm" --received "$tmp/clean.b.lcm" --resend-period "$resend" \
  >"$tmp/check.out" 2>&1
sed 's/^/  /' "$tmp/check.out"
[ "$(val received_versions)" = 1 ] && [ "$(val received_not_identical_to_sent)" = 0 ] &&
  [ "$(val received_never_sent)" = 0 ] && [ "$(val received_inconsistent)" = 0 ] &&
  ok "clean: all $(val received_messages) copies the controller's side received are byte-identical to the $(val sent_messages) the planner's side sent" ||
  bad "clean: received copies differ from the sent ones"
[ "$(val planned_versions)" = 1 ] && ok "clean: the planner planned and published the request (its side's log)" ||
  bad "clean: the planner's side logged $(val planned_versions) planned versions, expected 1"
[ "$(val received_min_knots)" -ge 20000 ] 2>/dev/null && ok "clean: $(val received_min_knots) knots, whole" ||
  bad "clean: the trajectory has $(val received_min_knots) knots (< 20,000, or it did not decode)"
[ "$(val final_status_version)" = "$(val latest_planned_version)" ] && [ "$(val controller_refusals)" = 0 ] &&
  ok "clean: the controller's status names version $(val final_status_version), it refused nothing (the plant refused $(val plant_refusals) late commands)" ||
  bad "clean: status version $(val final_status_version) (planned $(val latest_planned_version)), $(val controller_refusals) refusals by the controller"
grep -i "receive buffer\|smaller than" "$tmp"/*.err "$tmp"/*.relay 2>/dev/null | head -3

# ---- lossy: the latest version wins -----------------------------------------------------------
log_side a "$tmp/lossy.a.lcm" "$prefix/PLAN_STATUS"; la=$last_pid
log_side b "$tmp/lossy.b.lcm" "$prefix/(ARM_REFERENCE|CONTROLLER_STATUS|REFUSAL|ARM_STATE|ARM_COMMAND)"; lb=$last_pid
log_side b "$tmp/lossy.status.lcm" "$prefix/CONTROLLER_STATUS"; lst=$last_pid
run_nodes lossy --rule "$prefix/ARM_REFERENCE:datagram_loss=0.05" --seed "$seed"
for q in "$goal_plus" "$goal_minus" "$goal_r"; do
  # armctl's answer is not what this phase tests, and it can be lost: every socket in namespace A
  # receives each 3.8 MB copy (58 datagrams of 64 KB, which nearly fill an 8 MiB receive buffer
  # by the kernel's accounting) and its re-sends every 0.1 s, and armctl's small PLAN_STATUS
  # datagram, sent right after a copy, was seen dropped (twice, in both phases, before the
  # planner sent its answer ahead of the trajectory; a re-send can still precede it). Whether the planner planned and published each request
  # is checked below from its own side's log (planned_versions).
  if out=$(goal "$q"); then ok "lossy: plan answered: $out"; else
    echo "  note: armctl saw no answer ($out); the planner side's log is checked below"; fi
  sleep 4  # well past the 2.1 s plan's end, wherever the controller started it: not spliced
done
wait_version "$tmp/lossy.status.lcm" 2 25 && ok "lossy: the controller's status reached version 2" ||
  bad "lossy: the controller never named version 2"
sleep 0.3
stop_nodes; stop_logger "$la"; stop_logger "$lb"; stop_logger "$lst"
"$big_check" --prefix "$prefix" --sent "$tmp/lossy.a.lcm" --received "$tmp/lossy.b.lcm" --resend-period "$resend" \
  >"$tmp/check.out" 2>&1
sed 's/^/  /' "$tmp/check.out"
latest=$(val latest_planned_version)
[ "$(val planned_versions)" = 3 ] && ok "lossy: the planner planned and published all 3 requests (its side's log)" ||
  bad "lossy: the planner's side logged $(val planned_versions) planned versions, expected 3"
[ -n "$latest" ] && [ "$(val final_status_version)" = "$latest" ] &&
  ok "lossy: the controller ends on the planner's latest version $latest (after $(val latest_arrived_after) s, ~$(val latest_copies_sent_until_arrival) copies sent)" ||
  bad "lossy: the controller ends on version $(val final_status_version), the planner's latest is ${latest:-?}"
[ "$(val received_inconsistent)" = 0 ] && [ "$(val controller_refusals)" = 0 ] &&
  ok "lossy: every copy that arrived is whole and equal to the others of its version" || bad "lossy: a received copy is broken"
# Every version that arrived is a whole move of the base joint or joint 3 by 1.1 rad, wherever
# the arm was when it was planned (see the schedule above).
[ "$(val received_min_knots)" -ge 20000 ] 2>/dev/null &&
  ok "lossy: every version that arrived is a whole move ($(val received_min_knots) knots or more)" ||
  bad "lossy: a version that arrived has $(val received_min_knots) knots (< 20,000): see the schedule in this file's comment"
sent_refs=$(relay_count "$tmp/lossy.relay" "A->B" ARM_REFERENCE received)
dropped=$(relay_count "$tmp/lossy.relay" "A->B" ARM_REFERENCE dropped)
grep "ARM_REFERENCE" "$tmp/lossy.relay" | sed 's/^/  /'
[ "${dropped:-0}" -gt 0 ] && [ "${sent_refs:-0}" -gt "${dropped:-0}" ] &&
  ok "lossy: the relay dropped $dropped of $sent_refs ARM_REFERENCE copies (datagram_loss 0.05, seed $seed)" ||
  bad "lossy: relay ARM_REFERENCE counts: received ${sent_refs:-?}, dropped ${dropped:-?}"
finish
