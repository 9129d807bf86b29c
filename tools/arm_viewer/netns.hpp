// Opening a bus inside a network namespace while serving the page from ours: the launcher's
// nodes talk multicast on a namespace's loopback, and a browser on the host reaches only the
// host's 127.0.0.1. A socket keeps the namespace it was made in, so the viewer makes its LCM
// sockets inside and its listening socket outside. (arm-relay does the same for its two buses.)
#pragma once

#include <functional>
#include <string>

namespace arm::viewer {

/// Runs f with this thread in network namespace `name` (an `ip netns` name, or a path), then
/// returns to the thread's own; empty name: just f. Throws std::runtime_error naming the step.
void in_network_namespace(const std::string& name, const std::function<void()>& f);

}  // namespace arm::viewer
