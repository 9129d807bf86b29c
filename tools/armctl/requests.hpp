// The requests a client sends to a running system, built as armctl and the viewer bridge send
// them: selections, set points, planning goals with obstacles, sim control. Pure: no bus; the
// caller publishes. Bad input throws RequestError with a message that names the value.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "arm/messages/message_auth.hpp"
#include "arm_msgs/arm_state_t.hpp"
#include "arm_msgs/controller_select_t.hpp"
#include "arm_msgs/obstacle_t.hpp"
#include "arm_msgs/planner_request_t.hpp"
#include "arm_msgs/reference_trajectory_t.hpp"
#include "arm_msgs/sim_control_t.hpp"

namespace arm::requests {

/// A request that cannot be built from what was given (the message says which value and why).
class RequestError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// A fresh request id in 1..1e9 (controller_select_t and friends want > 0).
std::int64_t new_request_id();

/// [us] the utime a client stamps on what it sends: the newest state's in lockstep (sim time),
/// else wall time; wall time when no state has been seen.
std::int64_t stamp_utime(const arm_msgs::arm_state_t* newest_state);

/// The header every request carries: one client session, a seq per channel, and (for
/// selections, when a key is set) the HMAC tag.
class RequestStamper {
 public:
  explicit RequestStamper(std::int64_t session) : session_(session) {}
  [[nodiscard]] std::int64_t session() const { return session_; }
  std::optional<messages::AuthKey> auth_key;

  /// Sets utime, sender_id and seq, and signs a selection; call last, just before publishing.
  template <typename T>
  void stamp(T& msg, const std::string& channel, const arm_msgs::arm_state_t* newest_state) {
    msg.utime = stamp_utime(newest_state);
    msg.sender_id = session_;
    msg.seq = seq_[channel]++;
    if constexpr (std::is_same_v<T, arm_msgs::controller_select_t>) {
      if (auth_key) {
        messages::sign(msg, *auth_key, channel);
      } else {
        msg.mac_length = 0;
        msg.mac.clear();
      }
    }
  }

 private:
  std::int64_t session_;
  std::map<std::string, std::int64_t> seq_;
};

/// A controller_select_t: action (ACTION_*), law, gains as "name=value" / "name[j]=value"
/// (the scenario syntax, arm::launch::parse_gain), apply_at_utime (0 = next state).
arm_msgs::controller_select_t make_selection(int action, const std::string& law,
                                             const std::vector<std::string>& gains,
                                             std::int64_t apply_at_utime);

/// A fixed joint reference (INTERP_HOLD, one knot) for the arm whose newest state is `state`;
/// q must have one finite value per joint.
arm_msgs::reference_trajectory_t make_set_point(const std::vector<double>& q,
                                                const arm_msgs::arm_state_t& state);

/// An obstacle from its shape name ("sphere", "box", "cylinder") and values: x,y,z then the
/// radius (sphere), side lengths sx,sy,sz (box) or radius,length (cylinder) [m, base frame,
/// base axes]; every value finite, sizes > 0.
arm_msgs::obstacle_t make_obstacle(const std::string& shape, const std::vector<double>& values,
                                   int id, const std::string& name);
/// The command-line form "sphere:x,y,z,r" | "box:x,y,z,sx,sy,sz" | "cylinder:x,y,z,r,length".
arm_msgs::obstacle_t parse_obstacle(const std::string& text, int id);

/// A planning request to arm-planner: goal, obstacles, method.
struct GoalRequest {
  std::vector<double> position;  ///< [m] tool goal x,y,z (base frame), or empty
  std::vector<double> q;         ///< [rad] joint goal, or empty
  std::vector<arm_msgs::obstacle_t> obstacles;
  std::vector<std::string> params;  ///< "name=value" of the method
  std::string method = "objective", tool_link;
  double time_limit = 1.0;  ///< [s] planning budget
  bool plan_only = false;
};
arm_msgs::planner_request_t make_goal_request(const GoalRequest& goal);

/// Sim control: ACTION_PAUSE, ACTION_RESUME, ACTION_STEP (steps >= 1), ACTION_RESET.
arm_msgs::sim_control_t make_sim_control(int action, int steps);
/// ACTION_SET_PAYLOAD: a point mass [kg] at com [m] in the last body's frame.
arm_msgs::sim_control_t make_payload(double mass, const std::array<double, 3>& com);

/// The names of the ARM_FLAG_* bits set in an arm_state_t's arm_flags, in bit order (armctl's
/// status line and the viewer's status panel).
std::vector<std::string> arm_flag_names(std::int32_t flags);

}  // namespace arm::requests
