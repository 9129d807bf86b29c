// PlantCore's inputs: commands (authentication, the gate, the held values) and sim controls
// (pause, step, reset, set-state, payload), each applied or refused.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "arm/planner/objective_wire.hpp"
#include "arm_msgs/arm_command_t.hpp"
#include "arm_msgs/sim_control_t.hpp"
#include "arm_msgs/task_objective_t.hpp"
#include "command_fields.hpp"
#include "plant_core.hpp"

namespace arm::plant {

using arm_msgs::sim_control_t;

void PlantCore::command_undecodable(const std::string& why) {
  ++decode_refused_;
  refuse(true, "arm_command_t", 0, -1, Reason::kDecodeFailed, "", why);
}

void PlantCore::command(const arm_msgs::arm_command_t& msg) {
  if (options_.auth_key) {
    const messages::AuthResult a = messages::verify(msg, *options_.auth_key, channels_.command);
    if (a != messages::AuthResult::kOk) {
      ++unauthenticated_;
      refuse(true, "arm_command_t", msg.sender_id, msg.seq, Reason::kUnauthenticated, "mac",
             messages::describe(a));
      return;
    }
  }
  const CommandFields f = command_fields(msg);
  const std::int64_t trips = gate_.num_watchdog_trips();
  const Decision d = gate_.offer(f, view());
  if (gate_.num_watchdog_trips() != trips) note_watchdog_trip();  // tripped by this command
  switch (d.verdict) {
    case Verdict::kAccepted:
      if (f.armed) {
        held_input_.mode = f.mode == kModeVoltage ? InputMode::kVoltage : InputMode::kTorque;
        held_input_.value = Eigen::Map<const Eigen::VectorXd>(msg.value.data(), plant_.dof());
      }
      capture_hold_if_engaged();
      if (options_.clock == ClockMode::kLockstep) answer_ready_ = true;
      break;
    case Verdict::kIgnoredDuplicate:
      break;
    case Verdict::kRefused:
      refuse(true, "arm_command_t", msg.sender_id, msg.seq, d.reason, d.field, d.text);
      break;
  }
}

void PlantCore::objective_undecodable(const std::string& why) {
  refuse_objective(0, -1, Reason::kDecodeFailed, "", why);
}

void PlantCore::objective(const arm_msgs::task_objective_t& m) {
  // The controller's rules (controller/node/objective_input.cpp), so the plant's obstacles are
  // those of the objective the controller follows.
  if (m.sender_id <= 0) {
    refuse_objective(m.sender_id, m.seq, Reason::kOutOfRange, "sender_id", "must be > 0");
    return;
  }
  if (objective_sender_ == m.sender_id && objective_id_ == m.objective_id &&
      m.version <= objective_version_) {
    return;  // a re-send (the planner re-sends its objective every resend_period)
  }
  if (m.num_obstacles > kMaxContactObstacles) {
    refuse_objective(m.sender_id, m.seq, Reason::kOutOfRange, "num_obstacles",
                     fmt::format("{} obstacles; the plant's world holds at most {}",
                                 m.num_obstacles, kMaxContactObstacles));
    return;
  }
  planner::wire::Converted c = planner::wire::objective_from_message(m, plant_.base_model());
  if (!c.objective) {
    refuse_objective(m.sender_id, m.seq, static_cast<Reason>(c.error.reason_code), c.error.field,
                     c.error.text);
    return;
  }
  std::vector<ContactObstacle> obstacles = contact_obstacles(*c.objective);
  if (options_.clock == ClockMode::kLockstep && !same_obstacles(obstacles, plant_.obstacles())) {
    // A bus message reaches a lockstep plant at no fixed step (the planner and armctl are not
    // part of the handshake): taking it would make the run's states depend on scheduling.
    if (options_.log != nullptr && summary_.objectives_ignored == 0) {
      fmt::print(options_.log,
                 "{}: objective {} v{} from sender {} not applied: in lockstep the plant's "
                 "obstacles follow the scenario's objective and task events only "
                 "(plant/README.md, \"Contact\")\n",
                 options_.node_name, m.objective_id, m.version, m.sender_id);
    }
    ++summary_.objectives_ignored;
    return;
  }
  std::string why;
  if (!take_obstacles(
          obstacles,
          fmt::format("objective {} v{} of sender {}", m.objective_id, m.version, m.sender_id),
          &why)) {
    refuse_objective(m.sender_id, m.seq, Reason::kOutOfRange, "obstacles", why);
    return;
  }
  objective_sender_ = m.sender_id;
  objective_id_ = m.objective_id;
  objective_version_ = m.version;
  ++summary_.objectives_applied;
}

void PlantCore::sim_control_undecodable(const std::string& why) {
  refuse(false, "sim_control_t", 0, -1, Reason::kDecodeFailed, "", why);
}

void PlantCore::sim_control(const sim_control_t& m) {
  const char* type = "sim_control_t";
  auto no = [&](Reason reason, const std::string& field, const std::string& text) {
    refuse(false, type, m.sender_id, m.seq, reason, field, text);
  };
  if (m.sender_id <= 0)
    return no(Reason::kOutOfRange, "sender_id",
              fmt::format("sender_id must be > 0, got {}", m.sender_id));
  if (m.seq < 0)
    return no(Reason::kOutOfRange, "seq", fmt::format("seq must be >= 0, got {}", m.seq));
  if (m.request_id <= 0) {
    return no(Reason::kOutOfRange, "request_id",
              fmt::format("request_id must be > 0, got {}", m.request_id));
  }
  auto known = std::find_if(sim_senders_.begin(), sim_senders_.end(),
                            [&](const auto& p) { return p.first == m.sender_id; });
  if (known != sim_senders_.end() && m.seq <= known->second) {
    return no(Reason::kStale, "seq",
              fmt::format("seq {} is not above {}, the last seq accepted from sender {}", m.seq,
                          known->second, m.sender_id));
  }
  const int n = plant_.dof();
  switch (m.action) {
    case sim_control_t::ACTION_PAUSE:
      paused_ = true;
      step_budget_ = 0;
      break;
    case sim_control_t::ACTION_RESUME:
      paused_ = false;
      step_budget_ = 0;
      break;
    case sim_control_t::ACTION_STEP:
      if (m.step_count < 1) {
        return no(Reason::kOutOfRange, "step_count",
                  fmt::format("step_count must be >= 1, got {}", m.step_count));
      }
      if (!paused_) {
        return no(Reason::kNotAllowed, "action",
                  "ACTION_STEP while running; send ACTION_PAUSE first, then ACTION_STEP");
      }
      step_budget_ += m.step_count;
      break;
    case sim_control_t::ACTION_RESET:
      apply_reset(q_initial_, Eigen::VectorXd::Zero(n));
      break;
    case sim_control_t::ACTION_SET_STATE: {
      if (m.num_joints != n) {
        return no(
            Reason::kSizeMismatch, "num_joints",
            fmt::format("ACTION_SET_STATE has {} joints but the plant has {}", m.num_joints, n));
      }
      const model::Model& model = plant_.model();
      for (int i = 0; i < n; ++i) {
        const model::Joint& j = model.bodies[i].joint;
        const double q = m.q[static_cast<std::size_t>(i)], qd = m.qd[static_cast<std::size_t>(i)];
        if (!std::isfinite(q))
          return no(Reason::kNotFinite, fmt::format("q[{}]", i), fmt::format("q[{}] is {}", i, q));
        if (!std::isfinite(qd)) {
          return no(Reason::kNotFinite, fmt::format("qd[{}]", i),
                    fmt::format("qd[{}] is {}", i, qd));
        }
        if (q < j.lower || q > j.upper) {
          return no(Reason::kOutOfRange, fmt::format("q[{}]", i),
                    fmt::format("q[{}] = {} is outside joint '{}''s range [{}, {}]", i, q, j.name,
                                j.lower, j.upper));
        }
        if (std::abs(qd) > j.velocity_limit) {
          return no(Reason::kOutOfRange, fmt::format("qd[{}]", i),
                    fmt::format("|qd[{}]| = {} exceeds joint '{}''s velocity limit {}", i,
                                std::abs(qd), j.name, j.velocity_limit));
        }
      }
      apply_reset(Eigen::Map<const Eigen::VectorXd>(m.q.data(), n),
                  Eigen::Map<const Eigen::VectorXd>(m.qd.data(), n));
      break;
    }
    case sim_control_t::ACTION_SET_PAYLOAD: {
      const Eigen::Vector3d com(m.payload_com[0], m.payload_com[1], m.payload_com[2]);
      const std::string problem = payload_problem(plant_, m.payload_mass, com);
      if (!problem.empty()) {
        const bool mass_bad = problem.rfind("payload_mass", 0) == 0;
        return no(std::isfinite(mass_bad ? m.payload_mass : com.sum()) ? Reason::kOutOfRange
                                                                       : Reason::kNotFinite,
                  mass_bad ? "payload_mass" : "payload_com", problem);
      }
      plant_.set_payload(m.payload_mass, com);
      payload_since_utime_ = std::llround(plant_.time() * 1e6);
      payload_request_ = m.request_id;
      payload_request_sender_ = m.sender_id;
      payload_due_ = true;
      ++summary_.payload_changes;
      break;
    }
    default:
      return no(Reason::kUnknownCode, "action",
                fmt::format("action {} is not ACTION_PAUSE (1), RESUME (2), STEP (3), RESET (4), "
                            "SET_STATE (5) or SET_PAYLOAD (6)",
                            m.action));
  }
  if (known != sim_senders_.end()) {
    known->second = m.seq;
  } else {
    if (sim_senders_.size() >= 64) sim_senders_.erase(sim_senders_.begin());
    sim_senders_.emplace_back(m.sender_id, m.seq);
  }
  ++summary_.sim_controls_applied;
}

void PlantCore::apply_reset(const Eigen::VectorXd& q, const Eigen::VectorXd& qd) {
  plant_.set_state(q, qd);
  gate_.reset(view());
  capture_hold_if_engaged();
  applied_seq_ = -1;
  applied_sender_ = 0;
  applied_mode_ = 0;
  reset_flag_ = true;
  if (options_.clock == ClockMode::kLockstep) {
    // The state being waited for is obsolete: publish the new one and wait for its answer.
    answer_ready_ = false;
    (void)publish_state();  // a failure is in failed()
  }
}

}  // namespace arm::plant
