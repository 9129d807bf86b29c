// The controller's timed requests: a selection that arrived before the first state (due at it),
// a controller_select_t with apply_at_utime in the future, the initial --law, and a scenario's
// events (a law swap, a set point, an objective). Kept in (time, arrival) order and handed out
// in that order once due. Pure: no bus, no law; the controller core applies what it hands out.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "arm/controller/control_law.hpp"
#include "arm/task/objective.hpp"

namespace arm::controller {

/// One timed request. A set point (set_point true), an objective (objective set) or else a
/// selection (action: controller_select_t.ACTION_*).
struct TimedRequest {
  std::int64_t apply_utime = 0;  ///< [us] state time (utime), or sim time with sim_clock
  bool sim_clock = false;        ///< a scenario event: due by arm_state_t.sim_utime
  bool from_bus = false;         ///< counts against the bound on bus requests held
  bool set_point = false;        ///< a set-point event
  std::shared_ptr<const task::Objective> objective;  ///< an objective event
  std::int64_t sender = 0;                           ///< 0: not a request (the initial --law)
  std::int64_t request_id = 0;  ///< the request's id (a scenario event: its index + 1)
  int action = 0;
  std::string law;
  ParameterValues values;
  Eigen::VectorXd q;   ///< [rad] a set-point event's set point
  std::string origin;  ///< where it came from, for messages ("scenario.yaml: events[2]")
};

class SelectionSchedule {
 public:
  /// Adds `t` after every entry with the same time (equal times keep their arrival order).
  void add(TimedRequest t);
  /// The earliest entry in (time, arrival) order that is due at a state of time `utime` and sim
  /// time `sim_utime` [us], removed from the schedule; nullopt when none is due. Scenario events
  /// are due by sim time, requests by state time: the same clock in lockstep, different ones in
  /// realtime (wall time there).
  std::optional<TimedRequest> take_due(std::int64_t utime, std::int64_t sim_utime);
  [[nodiscard]] int size() const { return static_cast<int>(entries_.size()); }
  /// Entries from the bus (controller_select_t), which a bound limits.
  [[nodiscard]] int from_bus() const;

 private:
  std::vector<TimedRequest> entries_;
};

}  // namespace arm::controller
