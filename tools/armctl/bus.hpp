// armctl's view of the bus (Bus: the newest message of each kind on one prefix, the requests it
// sends) and its exit codes; armctl.cpp's command line and commands.cpp's commands share it.
#pragma once

#include <fmt/format.h>

#include <algorithm>
#include <functional>
#include <lcm/lcm-cpp.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "arm/messages/decode.hpp"
#include "arm/messages/message_auth.hpp"
#include "arm/messages/node_support.hpp"
#include "arm_msgs/arm_state_t.hpp"
#include "arm_msgs/controller_select_t.hpp"
#include "arm_msgs/controller_status_t.hpp"
#include "arm_msgs/lyapunov_report_t.hpp"
#include "arm_msgs/plan_status_t.hpp"
#include "arm_msgs/plant_payload_t.hpp"
#include "arm_msgs/reference_trajectory_t.hpp"
#include "arm_msgs/refusal_t.hpp"
#include "arm_msgs/sim_control_t.hpp"
#include "requests.hpp"

namespace arm::armctl {

using arm_msgs::arm_state_t;
using arm_msgs::controller_select_t;
using arm_msgs::controller_status_t;
using arm_msgs::lyapunov_report_t;
using arm_msgs::reference_trajectory_t;
using arm_msgs::refusal_t;
using arm_msgs::sim_control_t;

inline constexpr int kDone = 0, kRefused = 1, kUsage = 2, kSilent = 3;

class Failure : public std::runtime_error {
 public:
  Failure(int code, const std::string& what) : std::runtime_error(what), code_(code) {}
  [[nodiscard]] int code() const { return code_; }

 private:
  int code_;
};

// The bus as armctl sees it: the newest message of each kind on one prefix, and the requests
// it sends with its own session id and per-channel seq.
class Bus {
 public:
  Bus(const std::string& url, std::string prefix, double timeout)
      : lcm_(url), prefix_(std::move(prefix)), timeout_(timeout) {
    if (!lcm_.good()) {
      throw Failure(kSilent, fmt::format("cannot open LCM at '{}'; check --lcm-url",
                                         url.empty() ? "the default URL" : url));
    }
    lcm_.subscribe(".*", &Bus::on_message, this);
  }

  [[nodiscard]] const std::string& prefix() const { return prefix_; }
  [[nodiscard]] std::string channel(const char* name) const { return prefix_ + "/" + name; }
  [[nodiscard]] std::int64_t session() const { return stamper_.session(); }
  [[nodiscard]] double timeout() const { return timeout_; }

  std::optional<arm_state_t> state;
  std::optional<controller_status_t> status;
  std::optional<lyapunov_report_t> lyapunov;
  std::vector<refusal_t> refusals;  ///< since the start of armctl
  std::vector<arm_msgs::plan_status_t> plan_statuses;
  std::vector<arm_msgs::plant_payload_t> payloads;  // PLANT_PAYLOAD heard
  std::int64_t states_seen = 0, statuses_seen = 0;
  std::function<void(const controller_status_t&)> on_status;

  /// Handles messages until done() or `seconds` pass; returns done().
  bool wait(const std::function<bool()>& done, double seconds) {
    const double end = arm::messages::steady_seconds() + seconds;
    while (!done()) {
      const double left = end - arm::messages::steady_seconds();
      if (left <= 0.0) return false;
      const int ms = std::max(1, static_cast<int>(std::min(left, 0.05) * 1000.0));
      if (lcm_.handleTimeout(ms) < 0) throw Failure(kSilent, "LCM handle failed; check --lcm-url");
    }
    return true;
  }

  /// The prefix (if not given: the one arm that is on the bus) and its newest state.
  void need_state() {
    if (!wait([&] { return state.has_value(); }, timeout_)) {
      throw Failure(kSilent,
                    fmt::format("nothing answered on {} within {} s (--timeout): is the "
                                "plant running, on this --lcm-url{}?",
                                prefix_.empty() ? "<prefix>/ARM_STATE" : channel("ARM_STATE"),
                                timeout_, prefix_.empty() ? "" : " and --prefix"));
    }
  }

  /// Selections are signed with this key when set (--auth-key).
  std::optional<arm::messages::AuthKey>& auth_key() { return stamper_.auth_key; }

  template <typename T>
  void publish(const char* name, T& msg) {
    const std::string ch = channel(name);
    stamper_.stamp(msg, ch, state ? &*state : nullptr);
    if (lcm_.publish(ch, &msg) != 0) {
      throw Failure(kSilent, fmt::format("publishing on {} failed", ch));
    }
  }

 private:
  void on_message(const lcm::ReceiveBuffer* rbuf, const std::string& ch) {
    const auto slash = ch.rfind('/');
    if (slash == std::string::npos || slash == 0) return;
    const std::string p = ch.substr(0, slash), name = ch.substr(slash + 1);
    const bool ours = name == "ARM_STATE" || name == "CONTROLLER_STATUS" || name == "LYAPUNOV" ||
                      name == "REFUSAL" || name == "PLAN_STATUS" || name == "PLANT_PAYLOAD";
    if (!ours) return;
    if (prefix_.empty()) {
      if (name != "ARM_STATE" && name != "CONTROLLER_STATUS") return;
      prefix_ = p;  // the first arm heard (--prefix picks another)
    }
    if (p != prefix_) return;
    const int size = static_cast<int>(rbuf->data_size);
    if (name == "ARM_STATE") {
      if (auto m = arm::messages::decode<arm_state_t>(rbuf->data, size)) {
        state = std::move(m);
        ++states_seen;
      }
    } else if (name == "CONTROLLER_STATUS") {
      if (auto m = arm::messages::decode<controller_status_t>(rbuf->data, size)) {
        status = std::move(m);
        ++statuses_seen;
        if (on_status) on_status(*status);
      }
    } else if (name == "LYAPUNOV") {
      if (auto m = arm::messages::decode<lyapunov_report_t>(rbuf->data, size)) {
        lyapunov = std::move(m);
      }
    } else if (name == "PLAN_STATUS") {
      if (auto m = arm::messages::decode<arm_msgs::plan_status_t>(rbuf->data, size)) {
        plan_statuses.push_back(std::move(*m));
      }
    } else if (name == "PLANT_PAYLOAD") {
      if (auto m = arm::messages::decode<arm_msgs::plant_payload_t>(rbuf->data, size)) {
        payloads.push_back(std::move(*m));
      }
    } else if (auto m = arm::messages::decode<refusal_t>(rbuf->data, size)) {
      refusals.push_back(std::move(*m));
    }
  }

  lcm::LCM lcm_;
  std::string prefix_;
  double timeout_;
  arm::requests::RequestStamper stamper_{arm::messages::random_session_id()};
};

}  // namespace arm::armctl
