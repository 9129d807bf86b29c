// The directory of running arms (messages/arm_directory_t.lcm): how armctl, arm-viewer and
// arm-logger find an arm's LCM URL from its prefix (--arm PREFIX) when every arm has a bus of
// its own (arm-launch --arms). arm-directory publishes it; read_directory() listens for one whole
// round of it.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "arm_msgs/arm_directory_t.hpp"

namespace arm::directory {

/// The channel of the directory, on the directory URL (arm-launch's well-known bus URL).
inline constexpr const char* kChannel = "ARM_DIRECTORY";

/// One arm of the directory.
struct Entry {
  std::string prefix;   ///< channel prefix (<prefix>/ARM_STATE, ...)
  std::string lcm_url;  ///< the LCM URL that carries its channels
  std::string robot;    ///< robot its nodes run
  std::string nodes;    ///< "arm-plant@ns,arm-controller@ns,..."
};

/// What is wrong with one received entry ("" when nothing is): num_arms out of 1..10000, index
/// out of 0..num_arms-1, a prefix that is not a channel prefix, an empty URL or one that is not
/// an LCM URL (provider://...).
std::string entry_problem(const arm_msgs::arm_directory_t& m);

/// Listens on `url` (the directory URL; "" = LCM's default) for up to `timeout` seconds until it
/// holds every entry of one round of one sender, and returns them ordered by index. Throws
/// std::runtime_error saying what was heard (nothing; a partial round; malformed entries) when
/// it has none in time.
std::vector<Entry> read_directory(const std::string& url, double timeout);

/// The entry whose prefix is `prefix` in `arms`; throws std::runtime_error naming the prefixes
/// the directory has when there is none.
Entry find_arm(const std::vector<Entry>& arms, const std::string& prefix);

/// "the directory on <url>" for messages.
std::string describe_url(const std::string& url);

}  // namespace arm::directory
