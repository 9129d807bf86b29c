# shellcheck shell=bash
# Sourced by the wall-clock tests whose subject is a time bound (a watchdog, a timeout, a relay's
# delay) or exact delivery at a high rate (tests/safety, arm_relay_netns_test). It sets two
# command prefixes: node_prio for the nodes, relays and probes (SCHED_FIFO priority 20) and
# witness_prio for the loggers (SCHED_FIFO 10: below the nodes, above all normal work). A robot
# runs its realtime processes so; here it keeps a busy machine's other work (a CPU hog, builds
# and tests of other sessions, which the kernel's autogroups share the CPU with equally whatever
# a process's nice) from delaying them: at nice 0, and at nice -5, beside stress-ng and five
# builds they waited 50 to 300 ms for a CPU. Each loop sleeps between its 1 ms ticks, and the
# kernel's realtime throttling leaves the rest of the machine 5 % of every second in any case.
# Where realtime scheduling is refused (no CAP_SYS_NICE), nice -5 and nice -10.
if chrt -f 20 true 2>/dev/null; then
  node_prio=(chrt -f 20)
  witness_prio=(chrt -f 10)
else
  node_prio=(nice -n -5)
  witness_prio=(nice -n -10)
fi
