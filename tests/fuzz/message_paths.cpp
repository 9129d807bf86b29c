#include "message_paths.hpp"

#include <Eigen/Core>
#include <array>
#include <string>

#include "arm/messages/decode.hpp"
#include "arm/messages/wire_reader.hpp"
#include "arm_directory.hpp"
#include "arm_msgs/arm_command_t.hpp"
#include "arm_msgs/arm_directory_t.hpp"
#include "arm_msgs/arm_state_t.hpp"
#include "arm_msgs/contact_t.hpp"
#include "arm_msgs/controller_select_t.hpp"
#include "arm_msgs/controller_status_t.hpp"
#include "arm_msgs/lyapunov_report_t.hpp"
#include "arm_msgs/objective_term_t.hpp"
#include "arm_msgs/obstacle_t.hpp"
#include "arm_msgs/parameter_estimate_t.hpp"
#include "arm_msgs/plan_status_t.hpp"
#include "arm_msgs/planner_request_t.hpp"
#include "arm_msgs/reference_knot_t.hpp"
#include "arm_msgs/reference_trajectory_t.hpp"
#include "arm_msgs/refusal_t.hpp"
#include "arm_msgs/sim_control_t.hpp"
#include "arm_msgs/stall_event_t.hpp"
#include "arm_msgs/supervisor_event_t.hpp"
#include "arm_msgs/task_objective_t.hpp"
#include "command_fields.hpp"
#include "command_gate.hpp"
#include "controller_wire.hpp"
#include "message_types.hpp"
#include "wire_check.hpp"

namespace arm::fuzz {

namespace {

int as_int(std::size_t size) { return static_cast<int>(size); }

// The directory readers' path (tools/arm_directory): decode, then the checks of one entry.
void directory_entry(const std::uint8_t* data, std::size_t size) {
  const auto msg = messages::decode<arm_msgs::arm_directory_t>(data, as_int(size));
  if (msg) (void)directory::entry_problem(*msg);
}

// armlog's check of a payload on the channel that carries its type (armlog info/csv/plot run it
// on every logged event before decoding), and the field accessor csv and plot read it with.
void armlog_path(std::string_view suffix, const std::uint8_t* data, std::size_t size) {
  const std::string channel = "fuzz/" + std::string(suffix);
  const armlog::Classified c = armlog::classify(channel, data, size);
  if (c.type == nullptr || !c.problem.empty()) return;
  if (auto a = armlog::make_accessor(c.type->name)) {
    if (a->decode(data, size)) {
      for (std::size_t i = 0; i < a->field_names().size(); ++i) (void)armlog::to_text(a->get(i));
    }
  }
}

// arm-plant, <prefix>/ARM_COMMAND: count check, decode, then the CommandGate (PlantNode::
// on_command). Offered twice to a fresh gate so that the seq and duplicate rules run too.
void plant_command(const std::uint8_t* data, std::size_t size) {
  if (plant::command_counts_problem(data, as_int(size), arm_msgs::arm_command_t::getHash())) return;
  const auto msg = messages::decode<arm_msgs::arm_command_t>(data, as_int(size));
  if (!msg) return;
  for (const plant::ClockMode clock : {plant::ClockMode::kRealtime, plant::ClockMode::kLockstep}) {
    plant::CommandGateOptions o;
    o.dof = 2;
    o.has_motors = true;
    o.clock = clock;
    plant::CommandGate gate(o);
    const plant::CommandFields f = plant::command_fields(*msg);  // the node's own copy
    plant::PlantView view;
    view.session = msg->state_sender_id;  // as if it answered this plant (this start)
    view.nonce = msg->state_nonce;
    view.published_seq = msg->state_seq;
    view.now = 1.0;
    const plant::Decision d = gate.offer(f, view);
    if (d.accepted() && f.armed) {
      // What the node then copies out of the message (held_input_.value).
      const Eigen::VectorXd held = Eigen::Map<const Eigen::VectorXd>(msg->value.data(), o.dof);
      (void)held;
    }
    (void)gate.offer(f, view);
    (void)gate.watchdog(view);
  }
}

// arm-plant, <prefix>/SIM_CONTROL: count check and decode; the field checks are in
// PlantNode::on_sim_control (not a pure function).
void plant_sim_control(const std::uint8_t* data, std::size_t size) {
  if (plant::sim_control_counts_problem(data, as_int(size), arm_msgs::sim_control_t::getHash()))
    return;
  (void)messages::decode<arm_msgs::sim_control_t>(data, as_int(size));
}

// arm-controller, <prefix>/ARM_STATE, CONTROLLER_SELECT, ARM_REFERENCE: count check and decode;
// the field checks are in ControllerCore::on_state / on_select / on_reference.
template <typename T>
void controller_input(const std::uint8_t* data, std::size_t size,
                      std::optional<std::string> (*counts)(const void*, int, std::int64_t)) {
  if (counts(data, as_int(size), T::getHash())) return;
  (void)messages::decode<T>(data, as_int(size));
}

// Embedded types never travel alone; the nodes decode them inside their parent (whose harness
// covers that). Standalone, their array counts are checked as the parents' checks do before
// decode() may allocate for them.
void embedded_term(const std::uint8_t* data, std::size_t size) {
  messages::wire::Reader r{data, as_int(size)};
  if (messages::wire::fingerprint(r, arm_msgs::objective_term_t::getHash())) return;
  std::int32_t n = 0;
  if (r.skip(8) && r.string() && r.skip(8) && r.i32(n) &&
      messages::wire::fits("num_params", n, 8, r))
    return;
  (void)messages::decode<arm_msgs::objective_term_t>(data, as_int(size));
}
void embedded_knot(const std::uint8_t* data, std::size_t size) {
  messages::wire::Reader r{data, as_int(size)};
  if (messages::wire::fingerprint(r, arm_msgs::reference_knot_t::getHash())) return;
  std::int32_t n = 0;
  if (r.skip(8) && r.i32(n) && messages::wire::fits("num_joints", n, 24, r)) return;
  (void)messages::decode<arm_msgs::reference_knot_t>(data, as_int(size));
}
}  // namespace

bool receive_message(std::string_view type, const std::uint8_t* data, std::size_t size) {
  using namespace arm::controller::wire;
  if (size > kMaxPacket) return true;
  if (type == "arm_command_t") {
    plant_command(data, size);
    armlog_path("ARM_COMMAND", data, size);
  } else if (type == "sim_control_t") {
    plant_sim_control(data, size);
    armlog_path("SIM_CONTROL", data, size);
  } else if (type == "arm_state_t") {
    controller_input<arm_msgs::arm_state_t>(data, size, state_counts_problem);
    armlog_path("ARM_STATE", data, size);
  } else if (type == "controller_select_t") {
    controller_input<arm_msgs::controller_select_t>(data, size, select_counts_problem);
    armlog_path("CONTROLLER_SELECT", data, size);
  } else if (type == "reference_trajectory_t") {
    controller_input<arm_msgs::reference_trajectory_t>(data, size, reference_counts_problem);
    armlog_path("ARM_REFERENCE", data, size);
  } else if (type == "task_objective_t") {
    armlog_path("ARM_OBJECTIVE", data, size);
  } else if (type == "planner_request_t") {
    armlog_path("PLANNER_REQUEST", data, size);
  } else if (type == "controller_status_t") {
    armlog_path("CONTROLLER_STATUS", data, size);
  } else if (type == "stall_event_t") {
    armlog_path("ARM_STALL", data, size);
  } else if (type == "lyapunov_report_t") {
    armlog_path("LYAPUNOV", data, size);
  } else if (type == "plan_status_t") {
    armlog_path("PLAN_STATUS", data, size);
  } else if (type == "refusal_t") {
    armlog_path("REFUSAL", data, size);
  } else if (type == "supervisor_event_t") {
    armlog_path("SUPERVISOR", data, size);
  } else if (type == "provenance_t") {
    armlog_path("PROVENANCE", data, size);
  } else if (type == "arm_directory_t") {
    // armctl, arm-viewer and arm-logger --arm (tools/arm_directory): decode, then the entry checks
    directory_entry(data, size);
    armlog_path("ARM_DIRECTORY", data, size);
  } else if (type == "parameter_estimate_t") {
    // the run report's path: the count check, then decode
    if (!messages::wire::estimate_counts_problem(data, static_cast<int>(size),
                                                 arm_msgs::parameter_estimate_t::getHash())) {
      (void)messages::decode<arm_msgs::parameter_estimate_t>(data, static_cast<int>(size));
    }
  } else if (type == "objective_term_t") {
    embedded_term(data, size);
  } else if (type == "reference_knot_t") {
    embedded_knot(data, size);
  } else if (type == "obstacle_t") {
    // message_paths_model.cpp
  } else if (type == "contact_t") {
    // embedded in arm_state_t only: decoded alone, as a receiver of its parent would
    (void)messages::decode<arm_msgs::contact_t>(data, as_int(size));
  } else {
    return false;
  }
  return true;
}

}  // namespace arm::fuzz
