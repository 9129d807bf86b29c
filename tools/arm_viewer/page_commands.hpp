// What the page asks for, read from its JSON without trusting it. A command is one JSON object
// {"cmd": NAME, "id": ANY, ...}; "id" is echoed in the reply. Live commands become the bus
// requests armctl sends (tools/armctl/requests.hpp); replay commands move the replay clock.
//   live:   select {law, gains: {name: number | [numbers]},
//                   action: select|validate|update|deactivate}
//           set_point {q: [rad]}   goal {position: [m] | q: [rad], obstacles: [obstacle], method}
//           pause | resume | step {n} | reset
//   replay: seek {t: [s sim]} | play | pause | speed {value} | step {n}
//   obstacle: {shape: sphere|box|cylinder, position: [x,y,z], dims: [...]} (requests.hpp's
//             make_obstacle: radius | sides | radius, length)
// Bad input (not JSON, not an object, unknown command, wrong type, non-finite or out-of-range
// number) is a PageError naming what was wrong; PageInput counts them and answers the page.
#pragma once

#include <atomic>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <variant>

#include "arm_msgs/arm_state_t.hpp"
#include "arm_msgs/controller_select_t.hpp"
#include "arm_msgs/planner_request_t.hpp"
#include "arm_msgs/reference_trajectory_t.hpp"
#include "arm_msgs/sim_control_t.hpp"

namespace arm::viewer {

class PageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class ViewerMode { kLive, kReplay };

/// A request for the bus, built but not yet stamped (RequestStamper does that on publishing).
struct BusRequest {
  std::string channel_name;  ///< without the prefix, e.g. "CONTROLLER_SELECT"
  std::variant<arm_msgs::controller_select_t, arm_msgs::reference_trajectory_t,
               arm_msgs::planner_request_t, arm_msgs::sim_control_t>
      message;
  std::int64_t request_id = 0;  ///< the message's request/trajectory id, for the reply
};

struct ReplayRequest {
  enum class Kind { kSeek, kPlay, kPause, kSpeed, kStep };
  Kind kind = Kind::kPause;
  double value = 0.0;  ///< kSeek: [s sim]; kSpeed: factor (0.01..100); kStep: states (1..10000)
};

// clang-tidy 14 finds a possible throw under the implicit special members (through
// nlohmann::json); a PageCommand is a value made once per page message, as YamlAt is per file.
struct PageCommand {  // NOLINT(bugprone-exception-escape)
  nlohmann::json id;  ///< the page's "id", echoed in the reply (null if none)
  std::string cmd;
  std::variant<BusRequest, ReplayRequest> action;
};

/// Throws PageError. `newest_state` is needed by set_point (joint count and names).
PageCommand parse_page_command(const std::string& text, ViewerMode mode,
                               const arm_msgs::arm_state_t* newest_state);

/// {"type": "reply", "id", "cmd", "ok": true, ...extra}.
nlohmann::json ok_reply(const PageCommand& c, nlohmann::json extra = nlohmann::json::object());

/// Reads the page's messages; counts the bad ones (thread-safe).
class PageInput {
 public:
  struct Result {
    std::optional<PageCommand> command;  ///< set when the input was good
    nlohmann::json reply;                ///< the error reply when it was not
  };
  explicit PageInput(ViewerMode mode) : mode_(mode) {}
  Result read(const std::string& text, const arm_msgs::arm_state_t* newest_state);
  [[nodiscard]] long bad_inputs() const { return bad_inputs_.load(); }
  [[nodiscard]] ViewerMode mode() const { return mode_; }

 private:
  ViewerMode mode_;
  std::atomic<long> bad_inputs_{0};
};

}  // namespace arm::viewer
