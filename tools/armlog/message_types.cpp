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
#include "arm_msgs/arm_directory_t.hpp"
#include "arm_msgs/arm_state_t.hpp"
#include "arm_msgs/controller_select_t.hpp"
#include "arm_msgs/controller_status_t.hpp"
#include "arm_msgs/lyapunov_report_t.hpp"
#include "arm_msgs/parameter_estimate_t.hpp"
#include "arm_msgs/plan_status_t.hpp"
#include "arm_msgs/planner_request_t.hpp"
#include "arm_msgs/plant_payload_t.hpp"
#include "arm_msgs/provenance_t.hpp"
#include "arm_msgs/reference_trajectory_t.hpp"
#include "arm_msgs/refusal_t.hpp"
#include "arm_msgs/sim_control_t.hpp"
#include "arm_msgs/stall_event_t.hpp"
#include "arm_msgs/supervisor_event_t.hpp"
#include "arm_msgs/task_objective_t.hpp"
#include "big_endian.hpp"
#include "controller_wire.hpp"
#include "lcm_schema.hpp"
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
      info<arm_msgs::provenance_t>("PROVENANCE", decodes<arm_msgs::provenance_t>, true),
      info<arm_msgs::arm_directory_t>("ARM_DIRECTORY", decodes<arm_msgs::arm_directory_t>, true),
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

// A field of the message decoded last, as a Value: integers and booleans as int64 (booleans 0/1,
// as the C++ types hold them), floating point as double, strings; one-dimensional arrays of
// those as vectors; anything nested (struct-typed or multi-dimensional) as its JSON text.
Value to_value(const LcmField& f, const Json& v) {
  const bool floating = f.type == "double" || f.type == "float";
  const bool nested = f.nested != nullptr || f.dims.size() > 1;
  if (nested) return v.dump(-1, ' ', false, Json::error_handler_t::replace);
  auto scalar_int = [](const Json& x) -> std::int64_t {
    if (x.is_boolean()) return x.get<bool>() ? 1 : 0;
    return x.get<std::int64_t>();
  };
  if (f.dims.empty()) {
    if (floating) return v.get<double>();
    if (f.type == "string") return v.get<std::string>();
    return scalar_int(v);
  }
  if (floating) {
    std::vector<double> a;
    a.reserve(v.size());
    for (const Json& x : v) a.push_back(x.get<double>());
    return a;
  }
  if (f.type == "string") {
    std::vector<std::string> a;
    a.reserve(v.size());
    for (const Json& x : v) a.push_back(x.get<std::string>());
    return a;
  }
  std::vector<std::int64_t> a;
  a.reserve(v.size());
  for (const Json& x : v) a.push_back(scalar_int(x));
  return a;
}

// Every type through its messages/*.lcm definition (lcm_schema.hpp): no field list is written
// here, so a field added or renamed in messages/ is read under its new name.
class Generic final : public Accessor {
 public:
  explicit Generic(const LcmStruct& type) : type_(type) {
    for (const LcmField& f : type.fields) names_.push_back(f.name);
  }
  [[nodiscard]] std::string_view type_name() const override { return type_.name; }
  [[nodiscard]] const std::vector<std::string>& field_names() const override { return names_; }
  bool decode(const std::uint8_t* data, std::size_t size) override {
    try {
      msg_ = decode_json(type_, data, size);
    } catch (const std::exception&) {
      return false;
    }
    return true;
  }
  [[nodiscard]] Value get(std::size_t index) const override {
    const LcmField& f = type_.fields[index];
    return to_value(f, msg_.at(f.name));
  }
  [[nodiscard]] const Json& message() const override { return msg_; }
  [[nodiscard]] const LcmStruct& type() const override { return type_; }

 private:
  const LcmStruct& type_;
  std::vector<std::string> names_;
  Json msg_;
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
  const LcmStruct* s = lcm_struct(type_name);
  if (s == nullptr || s->embedded || type_by_name(type_name) == nullptr) return nullptr;
  return std::make_unique<Generic>(*s);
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
