// Opening a bus inside a network namespace: the launcher's nodes talk multicast on a namespace's
// loopback, and a socket keeps the namespace it was made in, so a process that runs f inside and
// then returns can talk on that namespace's bus while the rest of it (arm-relay's other bus, the
// viewer's listening socket) stays in its own. No LCM inside.
#pragma once

#include <functional>
#include <string>

namespace arm::messages {

/// The file of a network namespace: a name without '/' is one of `ip netns`
/// (/var/run/netns/NAME), anything else a path (e.g. /proc/PID/ns/net).
std::string netns_path(const std::string& name);

/// Runs f with this thread in network namespace `name` (see netns_path), then returns to the
/// thread's own; an empty name just runs f. Throws std::runtime_error naming the namespace and
/// the step that failed; an exception from f passes through after the thread has returned.
void in_network_namespace(const std::string& name, const std::function<void()>& f);

}  // namespace arm::messages
