#include "message_types.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <utility>

#include "arm/messages/decode.hpp"
#include "arm/messages/wire_reader.hpp"
#include "arm/planner/objective_wire.hpp"
#include "arm_msgs/arm_command_t.hpp"
#include "arm_msgs/arm_state_t.hpp"
#include "arm_msgs/controller_select_t.hpp"
#include "arm_msgs/controller_status_t.hpp"
#include "arm_msgs/lyapunov_report_t.hpp"
#include "arm_msgs/parameter_estimate_t.hpp"
#include "arm_msgs/plan_status_t.hpp"
#include "arm_msgs/planner_request_t.hpp"
#include "arm_msgs/plant_payload_t.hpp"
#include "arm_msgs/reference_trajectory_t.hpp"
#include "arm_msgs/refusal_t.hpp"
#include "arm_msgs/sim_control_t.hpp"
#include "arm_msgs/stall_event_t.hpp"
#include "arm_msgs/supervisor_event_t.hpp"
#include "arm_msgs/task_objective_t.hpp"
#include "big_endian.hpp"
#include "controller_wire.hpp"
#include "wire_check.hpp"

namespace arm::armlog {

namespace {

// A bounds-checked cursor over an encoded message, for the count checks written here.
struct Cursor {
  const std::uint8_t* data;
  int size;
  int pos = 8;  // after the fingerprint
  bool skip(int n) {
    if (n < 0 || size - pos < n) return false;
    pos += n;
    return true;
  }
  bool i32(std::int32_t& out) {
    if (size - pos < 4) return false;
    const std::uint32_t u = (std::uint32_t{data[pos]} << 24) |
                            (std::uint32_t{data[pos + 1]} << 16) |
                            (std::uint32_t{data[pos + 2]} << 8) | std::uint32_t{data[pos + 3]};
    std::memcpy(&out, &u, sizeof out);
    pos += 4;
    return true;
  }
  bool str() {
    std::int32_t len = 0;
    return i32(len) && len >= 1 && skip(len);
  }
};

std::string count_problem(const char* field, std::int32_t count, int min_bytes_each,
                          const Cursor& c) {
  if (count < 0) return fmt::format("{} is {} (negative)", field, count);
  if (std::int64_t{count} * min_bytes_each > c.size - c.pos) {
    return fmt::format("{} is {}, which needs at least {} bytes, but only {} follow", field, count,
                       std::int64_t{count} * min_bytes_each, c.size - c.pos);
  }
  return "";
}

template <typename T>
std::string decodes(const std::uint8_t* data, int size) {
  std::string why;
  if (!messages::decode<T>(data, size, &why))
    return fmt::format("does not decode as {}: {}", T::getTypeName(), why);
  return "";
}

std::string check_state(const std::uint8_t* d, int n) {
  if (auto p = controller::wire::state_counts_problem(d, n, arm_msgs::arm_state_t::getHash()))
    return *p;
  return decodes<arm_msgs::arm_state_t>(d, n);
}
std::string check_command(const std::uint8_t* d, int n) {
  if (auto p = plant::command_counts_problem(d, n, arm_msgs::arm_command_t::getHash())) return *p;
  return decodes<arm_msgs::arm_command_t>(d, n);
}
std::string check_sim(const std::uint8_t* d, int n) {
  if (auto p = plant::sim_control_counts_problem(d, n, arm_msgs::sim_control_t::getHash()))
    return *p;
  return decodes<arm_msgs::sim_control_t>(d, n);
}
std::string check_select(const std::uint8_t* d, int n) {
  if (auto p =
          controller::wire::select_counts_problem(d, n, arm_msgs::controller_select_t::getHash()))
    return *p;
  return decodes<arm_msgs::controller_select_t>(d, n);
}
std::string check_reference(const std::uint8_t* d, int n) {
  if (auto p = controller::wire::reference_counts_problem(
          d, n, arm_msgs::reference_trajectory_t::getHash()))
    return *p;
  return decodes<arm_msgs::reference_trajectory_t>(d, n);
}
std::string check_status(const std::uint8_t* d, int n) {
  // utime, sender_id, seq, lifecycle_state, active_law, note, num_params, then
  // param_names (>= 5 bytes each) and param_values (8 each)
  Cursor c{d, n};
  std::int32_t count = 0;
  if (c.skip(3 * 8 + 4) && c.str() && c.str() && c.i32(count)) {
    if (std::string p = count_problem("num_params", count, 5 + 8, c); !p.empty()) return p;
  }
  return decodes<arm_msgs::controller_status_t>(d, n);
}
std::string check_stall(const std::uint8_t* d, int n) {
  // utime, sender_id, seq, reason_code, reason, law_name, objective_id, objective_version,
  // state_seq, num_joints, then q and qd
  Cursor c{d, n};
  std::int32_t count = 0;
  if (c.skip(3 * 8 + 4) && c.str() && c.str() && c.skip(8 + 4 + 8) && c.i32(count)) {
    if (std::string p = count_problem("num_joints", count, 2 * 8, c); !p.empty()) return p;
  }
  return decodes<arm_msgs::stall_event_t>(d, n);
}
std::string check_lyapunov(const std::uint8_t* d, int n) {
  if (auto p =
          messages::wire::lyapunov_counts_problem(d, n, arm_msgs::lyapunov_report_t::getHash()))
    return *p;
  return decodes<arm_msgs::lyapunov_report_t>(d, n);
}
// The nodes' own count checks (arm-controller's ObjectiveInput, arm-planner's request handler,
// the report's estimate reader), then the full decode. What needs the robot (an objective's
// validation against the model) is left to resim and the nodes.
std::string check_objective(const std::uint8_t* d, int n) {
  if (auto p = planner::wire::objective_counts_problem(d, n)) return *p;
  return decodes<arm_msgs::task_objective_t>(d, n);
}
std::string check_request(const std::uint8_t* d, int n) {
  if (auto p = planner::wire::request_counts_problem(d, n)) return *p;
  return decodes<arm_msgs::planner_request_t>(d, n);
}
std::string check_estimate(const std::uint8_t* d, int n) {
  if (auto p =
          messages::wire::estimate_counts_problem(d, n, arm_msgs::parameter_estimate_t::getHash()))
    return *p;
  return decodes<arm_msgs::parameter_estimate_t>(d, n);
}

template <typename T>
TypeInfo info(std::string_view suffix, std::string (*check)(const std::uint8_t*, int), bool full) {
  return TypeInfo{T::getTypeName(), suffix, T::getHash(), check, full};
}

}  // namespace

const std::vector<TypeInfo>& known_types() {
  static const std::vector<TypeInfo> types = {
      info<arm_msgs::arm_state_t>("ARM_STATE", check_state, true),
      info<arm_msgs::arm_command_t>("ARM_COMMAND", check_command, true),
      info<arm_msgs::reference_trajectory_t>("ARM_REFERENCE", check_reference, true),
      info<arm_msgs::task_objective_t>("ARM_OBJECTIVE", check_objective, true),
      info<arm_msgs::controller_select_t>("CONTROLLER_SELECT", check_select, true),
      info<arm_msgs::controller_status_t>("CONTROLLER_STATUS", check_status, true),
      info<arm_msgs::lyapunov_report_t>("LYAPUNOV", check_lyapunov, true),
      info<arm_msgs::stall_event_t>("ARM_STALL", check_stall, true),
      info<arm_msgs::planner_request_t>("PLANNER_REQUEST", check_request, true),
      info<arm_msgs::plan_status_t>("PLAN_STATUS", decodes<arm_msgs::plan_status_t>, true),
      info<arm_msgs::sim_control_t>("SIM_CONTROL", check_sim, true),
      info<arm_msgs::refusal_t>("REFUSAL", decodes<arm_msgs::refusal_t>, true),
      info<arm_msgs::supervisor_event_t>("SUPERVISOR", decodes<arm_msgs::supervisor_event_t>, true),
      info<arm_msgs::parameter_estimate_t>("PARAMETER_ESTIMATE", check_estimate, true),
      info<arm_msgs::plant_payload_t>("PLANT_PAYLOAD", decodes<arm_msgs::plant_payload_t>, true),
  };
  return types;
}

const TypeInfo* type_by_fingerprint(std::int64_t fingerprint) {
  for (const TypeInfo& t : known_types()) {
    if (t.fingerprint == fingerprint) return &t;
  }
  return nullptr;
}

const TypeInfo* type_by_name(std::string_view name) {
  for (const TypeInfo& t : known_types()) {
    if (t.name == name) return &t;
  }
  return nullptr;
}

const TypeInfo* type_by_channel(std::string_view channel) {
  const std::size_t slash = channel.rfind('/');
  const std::string_view last =
      slash == std::string_view::npos ? channel : channel.substr(slash + 1);
  for (const TypeInfo& t : known_types()) {
    if (t.channel_suffix == last) return &t;
  }
  return nullptr;
}

namespace {

// Fingerprints of earlier versions of types, so that a log recorded before a message change is
// named as such, not as corrupted.
struct OlderVersion {
  std::string_view type;
  std::uint64_t fingerprint;
  std::string_view change;
};
constexpr OlderVersion kOlderVersions[] = {
    {"arm_state_t", 0x56c9c463d2f25865ULL, "before session_nonce was added"},
    {"arm_command_t", 0x9a2c70111e8c2e02ULL, "before state_nonce was added"},
};

}  // namespace

Classified classify(std::string_view channel, const std::uint8_t* data, std::size_t size) {
  Classified c;
  const TypeInfo* expected = type_by_channel(channel);
  if (size < 8) {
    if (expected != nullptr) {
      c.problem = fmt::format("{} bytes is shorter than the 8-byte type fingerprint of {}", size,
                              expected->name);
    }
    return c;
  }
  const auto fp = static_cast<std::int64_t>(be64(data));
  const TypeInfo* type = type_by_fingerprint(fp);
  if (expected != nullptr && type != expected) {
    for (const OlderVersion& old : kOlderVersions) {
      if (old.type == expected->name && old.fingerprint == static_cast<std::uint64_t>(fp)) {
        c.problem = fmt::format(
            "an {} of an earlier version of messages/{}.lcm (fingerprint {:#018x}, {}): the log "
            "was recorded by an older build and this one cannot decode it; read it with the "
            "build that recorded it, or record the run again",
            expected->name, expected->name, old.fingerprint, old.change);
        c.earlier_version = true;
        return c;
      }
    }
    c.problem = fmt::format(
        "type fingerprint {:#018x} is not {}'s ({:#018x}), which channel '{}' carries (corrupted, "
        "or logged with other messages/*.lcm)",
        static_cast<std::uint64_t>(fp), expected->name,
        static_cast<std::uint64_t>(expected->fingerprint), channel);
    return c;
  }
  if (type == nullptr) return c;
  c.type = type;
  if (size > static_cast<std::size_t>(1 << 30)) {
    c.problem = fmt::format("{} bytes is larger than any {}", size, type->name);
    return c;
  }
  c.problem = type->check(data, static_cast<int>(size));
  if (!c.problem.empty()) {
    c.problem = fmt::format("{} payload: {}", type->name, c.problem);
    return c;
  }
  if (size >= 32) {
    c.header = Header{static_cast<std::int64_t>(be64(data + 8)),
                      static_cast<std::int64_t>(be64(data + 16)),
                      static_cast<std::int64_t>(be64(data + 24))};
  }
  return c;
}

// ---- field access ------------------------------------------------------------------------

namespace {

Value val(std::int8_t x) { return std::int64_t{x}; }
Value val(std::int32_t x) { return std::int64_t{x}; }
Value val(std::int64_t x) { return x; }
Value val(double x) { return x; }
Value val(const std::string& x) { return x; }
Value val(const std::vector<double>& x) { return x; }
Value val(const std::vector<std::string>& x) { return x; }
Value val(const std::vector<std::int32_t>& x) {
  return std::vector<std::int64_t>(x.begin(), x.end());
}

template <typename T>
using Getter = Value (*)(const T&);

template <typename T>
struct Table {
  std::vector<std::string> names;
  std::vector<Getter<T>> getters;
  Table(std::initializer_list<std::pair<const char*, Getter<T>>> fields) {
    for (const auto& [n, g] : fields) {
      names.emplace_back(n);
      getters.push_back(g);
    }
  }
};

// NOLINTBEGIN(bugprone-macro-parentheses)
#define ARMLOG_FIELD(T, f)                  \
  {                                         \
#f, [](const T& m) { return val(m.f); } \
  }
// NOLINTEND(bugprone-macro-parentheses)

using arm_msgs::arm_command_t;
using arm_msgs::arm_state_t;
using arm_msgs::controller_status_t;
using arm_msgs::lyapunov_report_t;
using arm_msgs::refusal_t;
using arm_msgs::sim_control_t;

const Table<arm_state_t>& state_table() {
  static const Table<arm_state_t> t = {
      ARMLOG_FIELD(arm_state_t, utime),
      ARMLOG_FIELD(arm_state_t, sender_id),
      ARMLOG_FIELD(arm_state_t, seq),
      ARMLOG_FIELD(arm_state_t, session_nonce),
      ARMLOG_FIELD(arm_state_t, sim_utime),
      ARMLOG_FIELD(arm_state_t, step_count),
      ARMLOG_FIELD(arm_state_t, last_command_seq),
      ARMLOG_FIELD(arm_state_t, last_command_sender_id),
      ARMLOG_FIELD(arm_state_t, applied_mode),
      ARMLOG_FIELD(arm_state_t, arm_flags),
      ARMLOG_FIELD(arm_state_t, num_commands_applied),
      ARMLOG_FIELD(arm_state_t, num_commands_refused),
      ARMLOG_FIELD(arm_state_t, num_watchdog_trips),
      ARMLOG_FIELD(arm_state_t, num_joints),
      ARMLOG_FIELD(arm_state_t, joint_names),
      ARMLOG_FIELD(arm_state_t, q),
      ARMLOG_FIELD(arm_state_t, qd),
      ARMLOG_FIELD(arm_state_t, motor_q),
      ARMLOG_FIELD(arm_state_t, motor_qd),
      ARMLOG_FIELD(arm_state_t, tau_measured),
      ARMLOG_FIELD(arm_state_t, tau_applied),
      ARMLOG_FIELD(arm_state_t, voltage_applied),
      ARMLOG_FIELD(arm_state_t, motor_current),
      ARMLOG_FIELD(arm_state_t, joint_flags),
  };
  return t;
}

const Table<arm_command_t>& command_table() {
  static const Table<arm_command_t> t = {
      ARMLOG_FIELD(arm_command_t, utime),
      ARMLOG_FIELD(arm_command_t, sender_id),
      ARMLOG_FIELD(arm_command_t, seq),
      ARMLOG_FIELD(arm_command_t, state_seq),
      ARMLOG_FIELD(arm_command_t, state_sender_id),
      ARMLOG_FIELD(arm_command_t, state_nonce),
      ARMLOG_FIELD(arm_command_t, armed),
      ARMLOG_FIELD(arm_command_t, mode),
      ARMLOG_FIELD(arm_command_t, controller_name),
      ARMLOG_FIELD(arm_command_t, law_name),
      ARMLOG_FIELD(arm_command_t, num_joints),
      ARMLOG_FIELD(arm_command_t, value),
  };
  return t;
}

const Table<controller_status_t>& status_table() {
  static const Table<controller_status_t> t = {
      ARMLOG_FIELD(controller_status_t, utime),
      ARMLOG_FIELD(controller_status_t, sender_id),
      ARMLOG_FIELD(controller_status_t, seq),
      ARMLOG_FIELD(controller_status_t, lifecycle_state),
      ARMLOG_FIELD(controller_status_t, active_law),
      ARMLOG_FIELD(controller_status_t, note),
      ARMLOG_FIELD(controller_status_t, num_params),
      ARMLOG_FIELD(controller_status_t, param_names),
      ARMLOG_FIELD(controller_status_t, param_values),
      ARMLOG_FIELD(controller_status_t, num_swaps),
      ARMLOG_FIELD(controller_status_t, num_refused),
      ARMLOG_FIELD(controller_status_t, last_refusal_reason),
      ARMLOG_FIELD(controller_status_t, last_request_id),
      ARMLOG_FIELD(controller_status_t, last_request_sender_id),
      ARMLOG_FIELD(controller_status_t, last_request_result),
      ARMLOG_FIELD(controller_status_t, num_scheduled),
      ARMLOG_FIELD(controller_status_t, active_trajectory_id),
      ARMLOG_FIELD(controller_status_t, active_trajectory_version),
      ARMLOG_FIELD(controller_status_t, active_trajectory_start_utime),
      ARMLOG_FIELD(controller_status_t, active_objective_id),
      ARMLOG_FIELD(controller_status_t, active_objective_version),
      ARMLOG_FIELD(controller_status_t, num_cycles),
      ARMLOG_FIELD(controller_status_t, num_commands_sent),
      ARMLOG_FIELD(controller_status_t, num_states_missed),
      ARMLOG_FIELD(controller_status_t, num_inputs_refused),
      ARMLOG_FIELD(controller_status_t, last_state_seq),
      ARMLOG_FIELD(controller_status_t, v),
      ARMLOG_FIELD(controller_status_t, vdot),
      ARMLOG_FIELD(controller_status_t, guard_state),
      ARMLOG_FIELD(controller_status_t, guard_law),
      ARMLOG_FIELD(controller_status_t, guard_reason),
      ARMLOG_FIELD(controller_status_t, guard_trip_utime),
      ARMLOG_FIELD(controller_status_t, guard_num_joints),
      ARMLOG_FIELD(controller_status_t, guard_hold_q),
      ARMLOG_FIELD(controller_status_t, compute_time_mean),
      ARMLOG_FIELD(controller_status_t, compute_time_max),
  };
  return t;
}

const Table<lyapunov_report_t>& lyapunov_table() {
  static const Table<lyapunov_report_t> t = {
      ARMLOG_FIELD(lyapunov_report_t, utime),
      ARMLOG_FIELD(lyapunov_report_t, sender_id),
      ARMLOG_FIELD(lyapunov_report_t, seq),
      ARMLOG_FIELD(lyapunov_report_t, law_name),
      ARMLOG_FIELD(lyapunov_report_t, seed_reference),
      ARMLOG_FIELD(lyapunov_report_t, state_seq),
      ARMLOG_FIELD(lyapunov_report_t, objective_id),
      ARMLOG_FIELD(lyapunov_report_t, trajectory_id),
      ARMLOG_FIELD(lyapunov_report_t, v_unit),
      ARMLOG_FIELD(lyapunov_report_t, v),
      ARMLOG_FIELD(lyapunov_report_t, vdot_measured),
      ARMLOG_FIELD(lyapunov_report_t, vdot_predicted),
      ARMLOG_FIELD(lyapunov_report_t, vdot_tolerance),
      ARMLOG_FIELD(lyapunov_report_t, error_norm),
      ARMLOG_FIELD(lyapunov_report_t, error_bound),
      ARMLOG_FIELD(lyapunov_report_t, decay_rate),
      ARMLOG_FIELD(lyapunov_report_t, ultimate_bound),
      ARMLOG_FIELD(lyapunov_report_t, num_joints),
      ARMLOG_FIELD(lyapunov_report_t, q_desired),
      ARMLOG_FIELD(lyapunov_report_t, qd_desired),
      ARMLOG_FIELD(lyapunov_report_t, status),
      ARMLOG_FIELD(lyapunov_report_t, reason),
  };
  return t;
}

const Table<refusal_t>& refusal_table() {
  static const Table<refusal_t> t = {
      ARMLOG_FIELD(refusal_t, utime),
      ARMLOG_FIELD(refusal_t, sender_id),
      ARMLOG_FIELD(refusal_t, seq),
      ARMLOG_FIELD(refusal_t, node_name),
      ARMLOG_FIELD(refusal_t, channel),
      ARMLOG_FIELD(refusal_t, type_name),
      ARMLOG_FIELD(refusal_t, offending_sender_id),
      ARMLOG_FIELD(refusal_t, offending_seq),
      ARMLOG_FIELD(refusal_t, field),
      ARMLOG_FIELD(refusal_t, reason_code),
      ARMLOG_FIELD(refusal_t, reason),
      ARMLOG_FIELD(refusal_t, num_refused),
  };
  return t;
}

const Table<sim_control_t>& sim_table() {
  static const Table<sim_control_t> t = {
      ARMLOG_FIELD(sim_control_t, utime),      ARMLOG_FIELD(sim_control_t, sender_id),
      ARMLOG_FIELD(sim_control_t, seq),        ARMLOG_FIELD(sim_control_t, request_id),
      ARMLOG_FIELD(sim_control_t, action),     ARMLOG_FIELD(sim_control_t, step_count),
      ARMLOG_FIELD(sim_control_t, num_joints), ARMLOG_FIELD(sim_control_t, q),
      ARMLOG_FIELD(sim_control_t, qd),
  };
  return t;
}

#undef ARMLOG_FIELD

template <typename T>
class Typed final : public Accessor {
 public:
  explicit Typed(const Table<T>& table) : table_(table) {}
  [[nodiscard]] std::string_view type_name() const override { return T::getTypeName(); }
  [[nodiscard]] const std::vector<std::string>& field_names() const override {
    return table_.names;
  }
  bool decode(const std::uint8_t* data, std::size_t size) override {
    auto m = messages::decode<T>(data, static_cast<int>(size));
    if (!m) return false;
    msg_ = std::move(*m);
    return true;
  }
  [[nodiscard]] Value get(std::size_t index) const override { return table_.getters[index](msg_); }

 private:
  const Table<T>& table_;
  T msg_;
};

bool same_double(double a, double b) {
  return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b);
}

}  // namespace

std::optional<std::size_t> Accessor::find(std::string_view name) const {
  const auto& names = field_names();
  const auto it = std::find(names.begin(), names.end(), name);
  if (it == names.end()) return std::nullopt;
  return static_cast<std::size_t>(it - names.begin());
}

std::unique_ptr<Accessor> make_accessor(std::string_view type_name) {
  if (type_name == arm_state_t::getTypeName())
    return std::make_unique<Typed<arm_state_t>>(state_table());
  if (type_name == arm_command_t::getTypeName())
    return std::make_unique<Typed<arm_command_t>>(command_table());
  if (type_name == controller_status_t::getTypeName())
    return std::make_unique<Typed<controller_status_t>>(status_table());
  if (type_name == lyapunov_report_t::getTypeName())
    return std::make_unique<Typed<lyapunov_report_t>>(lyapunov_table());
  if (type_name == refusal_t::getTypeName())
    return std::make_unique<Typed<refusal_t>>(refusal_table());
  if (type_name == sim_control_t::getTypeName())
    return std::make_unique<Typed<sim_control_t>>(sim_table());
  return nullptr;
}

bool same_bits(const Value& a, const Value& b) {
  if (a.index() != b.index()) return false;
  if (const auto* x = std::get_if<double>(&a)) return same_double(*x, std::get<double>(b));
  if (const auto* x = std::get_if<std::vector<double>>(&a)) {
    const auto& y = std::get<std::vector<double>>(b);
    if (x->size() != y.size()) return false;
    for (std::size_t i = 0; i < x->size(); ++i) {
      if (!same_double((*x)[i], y[i])) return false;
    }
    return true;
  }
  return a == b;
}

std::string to_text(double x) {
  if (std::isnan(x)) return "nan";
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  return fmt::format("{:.17g}", x);
}

std::string to_text(const Value& v) {
  struct Visitor {
    std::string operator()(std::int64_t x) const { return fmt::format("{}", x); }
    std::string operator()(double x) const { return to_text(x); }
    std::string operator()(const std::string& x) const { return x; }
    std::string operator()(const std::vector<std::int64_t>& x) const {
      return fmt::format("[{}]", fmt::join(x, ", "));
    }
    std::string operator()(const std::vector<double>& x) const {
      std::string s;
      for (double d : x) {
        if (!s.empty()) s += ", ";
        s += to_text(d);
      }
      return "[" + s + "]";
    }
    std::string operator()(const std::vector<std::string>& x) const {
      return fmt::format("[{}]", fmt::join(x, ", "));
    }
  };
  return std::visit(Visitor{}, v);
}

}  // namespace arm::armlog
