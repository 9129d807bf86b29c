// armlog resim: re-runs the plant (arm::plant::Plant and the node's CommandGate, no bus) in
// lockstep on the commands and sim controls of a log and compares every state it produces with
// the logged one, byte for byte, naming the first differing field.
//
// The state fill is the node's own (plant::fill_state, plant/node/state_fill.hpp). The mapping
// from bus messages to Plant::step inputs is the one in plant/node/plant_node.cpp
// (PlantNode::on_command, on_sim_control, step_once, apply_reset), which keeps it in private
// member functions; it is mirrored here line for line until it moves to a shared function. The
// resim test (tests/armlog) fails the moment the two drift apart, because it compares against a
// log the real node wrote.
#include <fmt/format.h>
#include <fmt/ostream.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <deque>
#include <optional>

#include "arm/messages/decode.hpp"
#include "arm/model/data.hpp"
#include "arm/model/loaders.hpp"
#include "arm/plant/fallback.hpp"
#include "arm/plant/plant.hpp"
#include "arm/plant/plant_options.hpp"
#include "arm_msgs/arm_command_t.hpp"
#include "arm_msgs/arm_state_t.hpp"
#include "arm_msgs/sim_control_t.hpp"
#include "command_fields.hpp"
#include "command_gate.hpp"
#include "commands.hpp"
#include "common.hpp"
#include "state_fill.hpp"
#include "wire_check.hpp"

namespace arm::armlog {

namespace {

// The big-endian int64 at `pos` of a message checked to hold it (0 if it does not).
std::int64_t be64_at(const std::vector<std::uint8_t>& d, std::size_t pos) {
  if (d.size() < pos + 8) return 0;
  std::uint64_t v = 0;
  for (std::size_t k = 0; k < 8; ++k) v = (v << 8) | d[pos + k];
  return static_cast<std::int64_t>(v);
}

using arm_msgs::arm_state_t;
using arm_msgs::sim_control_t;
using plant::CommandGate;
using plant::Input;
using plant::InputMode;
using plant::Verdict;

plant::CommandGateOptions gate_options(const plant::Plant& p, double watchdog_timeout) {
  plant::CommandGateOptions g;
  g.dof = p.dof();
  g.has_motors = p.options().motors;
  g.watchdog_timeout = watchdog_timeout;
  g.clock = plant::ClockMode::kLockstep;
  return g;
}

// PlantNode's lockstep behaviour without the bus: messages in, encoded states out.
class LockstepPlant {
 public:
  LockstepPlant(const model::RobotDescription& robot, const plant::PlantOptions& options,
                std::int64_t session, std::int64_t nonce, const Eigen::VectorXd& q0)
      : plant_(robot, options),
        data_(robot.model),
        gate_(gate_options(plant_, 0.1)),
        session_(session),
        nonce_(nonce),
        q_initial_(q0) {
    const int n = plant_.dof();
    plant_.set_state(q_initial_, Eigen::VectorXd::Zero(n));
    q_hold_ = plant_.measurement().q;
    hold_epoch_ = gate_.fallback_epoch();
    held_input_.mode = InputMode::kTorque;
    held_input_.value = Eigen::VectorXd::Zero(n);
    state_.num_joints = n;
    for (int i = 0; i < n; ++i) state_.joint_names.push_back(robot.model.bodies[i].joint.name);
  }

  /// The first state (PlantNode::run_lockstep publishes it after draining the queue).
  void start() { publish_state(); }
  [[nodiscard]] bool started() const { return state_seq_ >= 0; }

  void on_command(const std::uint8_t* data, int size) {
    if (plant::command_counts_problem(data, size, arm_msgs::arm_command_t::getHash())) {
      ++decode_refused_;
      refused_since_publish_ = true;
      return;
    }
    const auto msg = messages::decode<arm_msgs::arm_command_t>(data, size);
    if (!msg) {
      ++decode_refused_;
      refused_since_publish_ = true;
      return;
    }
    const plant::CommandFields f = plant::command_fields(*msg);
    const plant::Decision d = gate_.offer(f, view());
    switch (d.verdict) {
      case Verdict::kAccepted:
        if (f.armed) {
          held_input_.mode =
              f.mode == plant::kModeVoltage ? InputMode::kVoltage : InputMode::kTorque;
          held_input_.value = Eigen::Map<const Eigen::VectorXd>(msg->value.data(), plant_.dof());
        }
        capture_hold_if_engaged();
        answer_ready_ = true;
        break;
      case Verdict::kIgnoredDuplicate:
        break;
      case Verdict::kRefused:
        refused_since_publish_ = true;
        last_refusal_ = d.text;
        break;
    }
    advance();
  }

  void on_sim_control(const std::uint8_t* data, int size) {
    if (plant::sim_control_counts_problem(data, size, sim_control_t::getHash())) return;
    const auto msg = messages::decode<sim_control_t>(data, size);
    if (!msg) return;
    const sim_control_t& m = *msg;
    if (m.sender_id <= 0 || m.seq < 0 || m.request_id <= 0) return;
    auto known = std::find_if(sim_senders_.begin(), sim_senders_.end(),
                              [&](const auto& p) { return p.first == m.sender_id; });
    if (known != sim_senders_.end() && m.seq <= known->second) return;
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
        if (m.step_count < 1 || !paused_) return;
        step_budget_ += m.step_count;
        break;
      case sim_control_t::ACTION_RESET:
        apply_reset(q_initial_, Eigen::VectorXd::Zero(n));
        break;
      case sim_control_t::ACTION_SET_STATE: {
        if (m.num_joints != n) return;
        const model::Model& model = plant_.model();
        for (int i = 0; i < n; ++i) {
          const model::Joint& j = model.bodies[i].joint;
          const double q = m.q[static_cast<std::size_t>(i)];
          const double qd = m.qd[static_cast<std::size_t>(i)];
          if (!std::isfinite(q) || !std::isfinite(qd) || q < j.lower || q > j.upper ||
              std::abs(qd) > j.velocity_limit)
            return;
        }
        apply_reset(Eigen::Map<const Eigen::VectorXd>(m.q.data(), n),
                    Eigen::Map<const Eigen::VectorXd>(m.qd.data(), n));
        break;
      }
      default:
        return;
    }
    if (known != sim_senders_.end()) {
      known->second = m.seq;
    } else {
      if (sim_senders_.size() >= 64) sim_senders_.erase(sim_senders_.begin());
      sim_senders_.emplace_back(m.sender_id, m.seq);
    }
    advance();
  }

  /// States produced and not yet taken, oldest first.
  std::deque<std::vector<std::uint8_t>>& produced() { return produced_; }
  [[nodiscard]] const CommandGate& gate() const { return gate_; }
  [[nodiscard]] double time() const { return plant_.time(); }
  [[nodiscard]] std::int64_t state_seq() const { return state_seq_; }
  [[nodiscard]] bool waiting_for_answer() const { return !answer_ready_; }
  [[nodiscard]] const std::string& last_refusal() const { return last_refusal_; }
  [[nodiscard]] std::int64_t decode_refused() const { return decode_refused_; }

 private:
  [[nodiscard]] plant::PlantView view() const {
    plant::PlantView v;
    v.session = session_;
    v.nonce = nonce_;
    v.published_seq = state_seq_;
    v.now = plant_.time();  // the node uses wall time; read by the session-hold timeout and
                            // the liveness of check 8's seq rule
    return v;
  }
  void capture_hold_if_engaged() {
    if (gate_.fallback_epoch() != hold_epoch_) {
      hold_epoch_ = gate_.fallback_epoch();
      q_hold_ = plant_.measurement().q;
    }
  }
  [[nodiscard]] bool can_step() const { return !paused_ || step_budget_ > 0; }
  void advance() {
    if (answer_ready_ && can_step() && started()) {
      answer_ready_ = false;
      step_once();
      publish_state();
    }
  }
  void apply_reset(const Eigen::VectorXd& q, const Eigen::VectorXd& qd) {
    plant_.set_state(q, qd);
    gate_.reset(view());
    capture_hold_if_engaged();
    applied_seq_ = -1;
    applied_sender_ = 0;
    applied_mode_ = 0;
    reset_flag_ = true;
    answer_ready_ = false;
    if (started()) publish_state();
  }
  void step_once() {
    const bool fallback = gate_.in_fallback();
    const Input* input = &held_input_;
    if (fallback) {
      const plant::Measurement& meas = plant_.measurement();
      step_input_.mode = InputMode::kTorque;
      step_input_.value = plant::fallback_torque(plant_.model(), data_, plant_.options().fallback,
                                                 q_hold_, meas.q, meas.qd);
      input = &step_input_;
    }
    plant_.step(*input);
    applied_seq_ = gate_.command_seq();
    applied_sender_ = gate_.command_sender();
    applied_mode_ = fallback ? plant::kModeTorque : static_cast<int>(held_input_.mode);
    if (paused_ && step_budget_ > 0) --step_budget_;
  }
  void publish_state() {
    const std::int64_t t =
        std::llround(static_cast<double>(plant_.step_count()) * plant_.dt() * 1e6);
    arm_state_t& s = state_;
    plant::StateStamp st;
    st.utime = t;
    st.sender_id = session_;
    st.seq = state_seq_ + 1;
    st.session_nonce = nonce_;
    st.last_command_seq = applied_seq_;
    st.last_command_sender_id = applied_sender_;
    st.applied_mode = applied_mode_;
    st.lockstep = true;
    st.invalid_command = refused_since_publish_;
    st.paused = paused_;
    st.reset = reset_flag_;
    st.refused_before_gate = decode_refused_;
    plant::fill_state(s, plant_, gate_, st);
    std::vector<std::uint8_t> bytes(static_cast<std::size_t>(s.getEncodedSize()));
    s.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
    produced_.push_back(std::move(bytes));
    state_seq_ = s.seq;
    refused_since_publish_ = false;
    reset_flag_ = false;
  }

  plant::Plant plant_;
  model::Data data_;
  CommandGate gate_;
  std::int64_t session_;
  std::int64_t nonce_;  // the logged start's session_nonce
  Eigen::VectorXd q_initial_, q_hold_;
  Input held_input_, step_input_;
  arm_state_t state_;
  std::deque<std::vector<std::uint8_t>> produced_;
  std::vector<std::pair<std::int64_t, std::int64_t>> sim_senders_;
  std::string last_refusal_;
  std::uint64_t hold_epoch_ = 0;
  std::int64_t state_seq_ = -1;
  std::int64_t applied_seq_ = -1, applied_sender_ = 0;
  std::int64_t decode_refused_ = 0;
  std::int64_t step_budget_ = 0;
  int applied_mode_ = 0;
  bool answer_ready_ = false;
  bool paused_ = false;
  bool reset_flag_ = false;
  bool refused_since_publish_ = false;
};

std::string bits(double x) {
  std::uint64_t u = 0;
  std::memcpy(&u, &x, sizeof u);
  return fmt::format("{:#018x}", u);
}

// "q[1]: logged 0.5 (0x...) resim 0.50000000000000011 (0x...)" for the first differing field.
std::string first_difference(const std::vector<std::uint8_t>& logged,
                             const std::vector<std::uint8_t>& produced) {
  auto a = make_accessor("arm_state_t");
  auto b = make_accessor("arm_state_t");
  if (!a->decode(logged.data(), logged.size())) return "the logged state does not decode";
  b->decode(produced.data(), produced.size());
  for (std::size_t f = 0; f < a->field_names().size(); ++f) {
    const Value x = a->get(f), y = b->get(f);
    if (same_bits(x, y)) continue;
    const std::string& name = a->field_names()[f];
    if (const auto* u = std::get_if<std::vector<double>>(&x)) {
      const auto& v = std::get<std::vector<double>>(y);
      for (std::size_t i = 0; i < std::min(u->size(), v.size()); ++i) {
        if (std::bit_cast<std::uint64_t>((*u)[i]) != std::bit_cast<std::uint64_t>(v[i])) {
          return fmt::format("{}[{}]: logged {} ({}), resim {} ({}), difference {}", name, i,
                             to_text((*u)[i]), bits((*u)[i]), to_text(v[i]), bits(v[i]),
                             to_text(v[i] - (*u)[i]));
        }
      }
    }
    if (const auto* d = std::get_if<double>(&x)) {
      return fmt::format("{}: logged {} ({}), resim {} ({})", name, to_text(*d), bits(*d),
                         to_text(std::get<double>(y)), bits(std::get<double>(y)));
    }
    return fmt::format("{}: logged {}, resim {}", name, to_text(x), to_text(y));
  }
  return "the encodings differ in bytes no field explains";
}

}  // namespace

int run_resim(const ResimOptions& o, std::ostream& out, std::ostream& err) {
  model::RobotDescription robot;
  try {
    robot = model::load_robot(o.robot, model::robot_search_path(o.robots_dir));
  } catch (const std::exception& e) {
    throw InputError(fmt::format("--robot {}: {}", o.robot, e.what()));
  }
  plant::PlantOptions plant_options;
  if (!o.scenario.empty()) {
    try {
      plant_options = plant::load_plant_options(o.scenario, "plant");
    } catch (const std::exception& e) {
      throw InputError(fmt::format("--scenario {}: {}", o.scenario, e.what()));
    }
  }
  const int n = robot.model.dof();

  std::string prefix = o.prefix;
  std::string ch_state, ch_command, ch_sim;
  auto set_channels = [&] {
    ch_state = prefix + "/ARM_STATE";
    ch_command = prefix + "/ARM_COMMAND";
    ch_sim = prefix + "/SIM_CONTROL";
  };
  if (!prefix.empty()) set_channels();

  std::optional<LockstepPlant> sim;
  std::int64_t session = 0, nonce = 0;
  std::int64_t compared = 0, resends = 0, other_sessions = 0, last_logged_seq = -1;
  std::vector<std::uint8_t> last_logged;
  std::string mismatch;
  // Commands and sim controls logged before the first state: the node drained them (and refused
  // them at its start guard) before publishing state 0.
  std::vector<std::pair<std::string, std::vector<std::uint8_t>>> early;

  auto fail = [&](const Event& e, std::int64_t seq, const std::string& what) {
    mismatch = fmt::format("resim: MISMATCH at event #{} (byte offset {}){}: {}", e.index, e.offset,
                           seq >= 0 ? fmt::format(", state seq {}", seq) : "", what);
    return false;
  };

  MalformedSeen malformed;  // states before the session's first one: resim needs them
  const ScanResult r = scan_log(
      o.log, ScanOptions{o.skip_damaged, "resim", true},
      [&](const Event& e, const Classified& c) {
        if (!sim && !c.problem.empty() && (prefix.empty() || e.channel == ch_state)) {
          const TypeInfo* t = type_by_channel(e.channel);
          if (t != nullptr && t->name == "arm_state_t") malformed.note(e, c);
        }
        if (prefix.empty() && c.problem.empty() && c.type != nullptr &&
            c.type->name == "arm_state_t") {
          const std::string suffix = "/ARM_STATE";
          if (e.channel.size() > suffix.size()) {
            prefix = e.channel.substr(0, e.channel.size() - suffix.size());
            set_channels();
          }
        }
        if (!sim && e.channel != ch_state) {
          const TypeInfo* t = type_by_channel(e.channel);
          if (t != nullptr && (t->name == "arm_command_t" || t->name == "sim_control_t"))
            early.emplace_back(e.channel, e.data);
          return true;
        }
        const int size = static_cast<int>(e.data.size());
        if (e.channel == ch_state) {
          if (!c.problem.empty()) {
            if (!sim) return true;
            return fail(e, -1, "the logged state is malformed: " + c.problem);
          }
          if (!c.header) return true;
          if (!sim) {
            const auto s = messages::decode<arm_state_t>(e.data.data(), size);
            if (!s) return true;
            if ((s->arm_flags & arm_state_t::ARM_FLAG_LOCKSTEP) == 0) {
              throw InputError(fmt::format(
                  "'{}' is not a lockstep log: the first state on {} lacks ARM_FLAG_LOCKSTEP; "
                  "resim reproduces lockstep runs only",
                  o.log, ch_state));
            }
            if (s->seq != 0) {
              throw InputError(fmt::format(
                  "the log starts at state seq {} of plant session {} on {}; resim needs the "
                  "session from its first state (seq 0)",
                  s->seq, s->sender_id, ch_state));
            }
            if (s->num_joints != n || s->joint_names.size() != static_cast<std::size_t>(n)) {
              throw InputError(fmt::format("the log's states have {} joints but robot '{}' has {}",
                                           s->num_joints, robot.model.name, n));
            }
            for (int i = 0; i < n; ++i) {
              if (s->joint_names[static_cast<std::size_t>(i)] != robot.model.bodies[i].joint.name)
                throw InputError(
                    fmt::format("the log's joint {} is '{}' but robot '{}' calls it '{}'", i,
                                s->joint_names[static_cast<std::size_t>(i)], robot.model.name,
                                robot.model.bodies[i].joint.name));
            }
            Eigen::VectorXd q0;
            if (!o.initial_q.empty()) {
              if (static_cast<int>(o.initial_q.size()) != n)
                throw InputError(
                    fmt::format("--initial-q has {} entries but robot '{}' has {} joints",
                                o.initial_q.size(), robot.model.name, n));
              q0 = Eigen::Map<const Eigen::VectorXd>(o.initial_q.data(), n);
            } else {
              q0 = Eigen::Map<const Eigen::VectorXd>(s->q.data(), n);
            }
            session = s->sender_id;
            nonce = s->session_nonce;
            try {
              sim.emplace(robot, plant_options, session, nonce, q0);
            } catch (const std::exception& ex) {
              throw InputError(fmt::format("cannot build the plant: {}", ex.what()));
            }
            for (const auto& [channel, data] : early) {
              const int sz = static_cast<int>(data.size());
              if (channel == ch_command) sim->on_command(data.data(), sz);
              if (channel == ch_sim) sim->on_sim_control(data.data(), sz);
            }
            early.clear();
            sim->start();
          }
          // Another plant session, or a later start of this one (same fixed id, another nonce:
          // session_nonce follows the 3 header fields).
          if (c.header->sender_id != session || be64_at(e.data, 8 + 3 * 8) != nonce) {
            ++other_sessions;
            return true;
          }
          const std::int64_t seq = c.header->seq;
          if (seq == last_logged_seq) {
            ++resends;
            if (e.data != last_logged)
              return fail(e, seq, "a re-send differs from the state first sent with this seq");
            return true;
          }
          auto& queue = sim->produced();
          while (!queue.empty()) {
            const auto head = messages::decode<arm_state_t>(queue.front().data(),
                                                            static_cast<int>(queue.front().size()));
            if (head && head->seq < seq) {
              queue.pop_front();  // the logger missed it
              continue;
            }
            break;
          }
          if (queue.empty()) {
            return fail(e, seq,
                        fmt::format("resim has no state seq {}: it is still waiting for an "
                                    "accepted answer to state {}{}",
                                    seq, sim->state_seq(),
                                    sim->last_refusal().empty()
                                        ? " (the log holds no command answering it)"
                                        : " (it refused: " + sim->last_refusal() + ")"));
          }
          const std::vector<std::uint8_t> produced = std::move(queue.front());
          queue.pop_front();
          if (produced != e.data) return fail(e, seq, first_difference(e.data, produced));
          ++compared;
          last_logged_seq = seq;
          last_logged = e.data;
          return true;
        }
        if (e.channel == ch_command) sim->on_command(e.data.data(), size);
        if (e.channel == ch_sim) sim->on_sim_control(e.data.data(), size);
        return true;
      },
      err,
      [&] {
        return sim ? fmt::format("sim t = {:.3f} s, {} states compared", sim->time(), compared)
                   : "";
      });

  if (!mismatch.empty()) {
    fmt::print(out, "{}\n", mismatch);
    report_damage(r, o.skip_damaged, err);
    return kExitMismatch;
  }
  if (!sim) {
    if (const int damaged = report_damage(r, o.skip_damaged, err, malformed); damaged != kExitOk) {
      fmt::print(err, "armlog: resim: no usable state before the damage\n");
      return damaged;
    }
    throw InputError(fmt::format("no state in '{}' ({})", o.log,
                                 prefix.empty() ? "no channel ends in /ARM_STATE"
                                                : fmt::format("none usable on {}", ch_state)));
  }
  const auto extra = static_cast<std::int64_t>(sim->produced().size());
  fmt::print(
      out,
      "resim: {} states of plant session {} on {} reproduced bit for bit ({} re-sends "
      "identical; commands applied {}, refused {}){}{}\n",
      compared, session, ch_state, resends, sim->gate().num_accepted(),
      sim->gate().num_refused() + sim->decode_refused(),
      extra > 0 ? fmt::format("; {} state(s) produced past the end of the log, not compared", extra)
                : "",
      other_sessions > 0
          ? fmt::format("; {} states of other plant sessions ignored", other_sessions)
          : "");
  return report_damage(r, o.skip_damaged, err, malformed);
}

}  // namespace arm::armlog
