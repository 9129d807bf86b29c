#include "arm/messages/network_namespace.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <sched.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace arm::messages {

std::string netns_path(const std::string& name) {
  return name.find('/') == std::string::npos ? "/var/run/netns/" + name : name;
}

void in_network_namespace(const std::string& name, const std::function<void()>& f) {
  if (name.empty()) {
    f();
    return;
  }
  const std::string path = netns_path(name);
  const int target = open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (target < 0) {
    throw std::runtime_error(fmt::format("network namespace '{}': cannot open {}: {}", name, path,
                                         std::strerror(errno)));
  }
  const int home = open("/proc/thread-self/ns/net", O_RDONLY | O_CLOEXEC);
  if (home < 0 || setns(target, CLONE_NEWNET) != 0) {
    const std::string why = std::strerror(errno);
    close(target);
    if (home >= 0) close(home);
    throw std::runtime_error(fmt::format("network namespace '{}': cannot enter it: {}", name, why));
  }
  close(target);
  try {
    f();
  } catch (...) {
    (void)setns(home, CLONE_NEWNET);
    close(home);
    throw;
  }
  const int rc = setns(home, CLONE_NEWNET);
  close(home);
  if (rc != 0) {
    throw std::runtime_error(
        fmt::format("network namespace '{}': cannot return to the process's own", name));
  }
}

}  // namespace arm::messages
