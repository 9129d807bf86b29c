#include "arm_directory.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <lcm/lcm-cpp.hpp>
#include <map>
#include <stdexcept>
#include <utility>

#include "arm/messages/decode.hpp"
#include "arm/messages/node_support.hpp"

namespace arm::directory {

namespace {

constexpr int kMaxArms = 10000;

// Entries heard so far, per (sender, round); the first round that is whole wins.
struct Collector {
  std::map<std::pair<std::int64_t, std::int64_t>, std::map<int, Entry>> rounds;
  std::map<std::pair<std::int64_t, std::int64_t>, int> sizes;
  std::vector<Entry> whole;
  long heard = 0;
  long malformed = 0;
  std::string last_problem;

  void on(const lcm::ReceiveBuffer* rbuf, const std::string& /*channel*/) {
    ++heard;
    std::string why;
    const auto m = messages::decode<arm_msgs::arm_directory_t>(
        rbuf->data, static_cast<int>(rbuf->data_size), &why);
    if (!m) {
      ++malformed;
      last_problem = "does not decode as arm_directory_t: " + why;
      return;
    }
    if (const std::string p = entry_problem(*m); !p.empty()) {
      ++malformed;
      last_problem = p;
      return;
    }
    const auto key = std::make_pair(m->sender_id, m->round);
    sizes[key] = m->num_arms;
    rounds[key][m->index] = Entry{m->prefix, m->lcm_url, m->robot, m->nodes};
    if (whole.empty() && static_cast<int>(rounds[key].size()) == m->num_arms) {
      for (const auto& kv : rounds[key]) whole.push_back(kv.second);
    }
  }
};

}  // namespace

std::string entry_problem(const arm_msgs::arm_directory_t& m) {
  if (m.num_arms < 1 || m.num_arms > kMaxArms)
    return fmt::format("num_arms {} is outside 1..{}", m.num_arms, kMaxArms);
  if (m.index < 0 || m.index >= m.num_arms)
    return fmt::format("index {} is outside 0..{} (num_arms {})", m.index, m.num_arms - 1,
                       m.num_arms);
  if (!messages::valid_channel_prefix(m.prefix))
    return fmt::format("prefix '{}' is not a channel prefix", m.prefix);
  if (m.lcm_url.find("://") == std::string::npos || m.lcm_url.starts_with("://"))
    return fmt::format("lcm_url '{}' of arm '{}' is not an LCM URL (provider://...)", m.lcm_url,
                       m.prefix);
  return "";
}

std::string describe_url(const std::string& url) {
  return url.empty() ? std::string("LCM's default URL") : fmt::format("'{}'", url);
}

std::vector<Entry> read_directory(const std::string& url, double timeout) {
  lcm::LCM lcm(url);
  if (!lcm.good())
    throw std::runtime_error(fmt::format("cannot open LCM at {}", describe_url(url)));
  Collector c;
  lcm::Subscription* sub = lcm.subscribe(kChannel, &Collector::on, &c);
  if (sub != nullptr) sub->setQueueCapacity(kMaxArms);
  const double end = messages::steady_seconds() + timeout;
  while (c.whole.empty()) {
    const double left = end - messages::steady_seconds();
    if (left <= 0.0 || messages::stop_signalled()) break;
    const int ms = std::max(1, std::min(100, static_cast<int>(left * 1000.0)));
    if (lcm.handleTimeout(ms) < 0) break;
  }
  if (!c.whole.empty()) return c.whole;
  if (c.heard == 0) {
    throw std::runtime_error(fmt::format(
        "no arm directory ({}) on {} within {} s: is arm-launch --arms (or arm-directory) running, "
        "and is this the run's namespace and bus URL?",
        kChannel, describe_url(url), timeout));
  }
  if (c.malformed == c.heard) {
    throw std::runtime_error(fmt::format("{} message(s) on {} of {} within {} s, none readable: {}",
                                         c.heard, kChannel, describe_url(url), timeout,
                                         c.last_problem));
  }
  int best = 0, of = 0;
  for (const auto& [key, entries] : c.rounds) {
    if (static_cast<int>(entries.size()) > best) {
      best = static_cast<int>(entries.size());
      of = c.sizes[key];
    }
  }
  throw std::runtime_error(fmt::format(
      "the arm directory on {} was not whole within {} s: at most {} of {} entries of one round "
      "arrived (datagrams lost? give a longer --timeout)",
      describe_url(url), timeout, best, of));
}

Entry find_arm(const std::vector<Entry>& arms, const std::string& prefix) {
  std::string known;
  for (const Entry& e : arms) {
    if (e.prefix == prefix) return e;
    if (known.size() < 400) known += (known.empty() ? "" : ", ") + e.prefix;
  }
  throw std::runtime_error(fmt::format("the arm directory has no arm '{}'; its {} arm(s): {}",
                                       prefix, arms.size(), known));
}

}  // namespace arm::directory
