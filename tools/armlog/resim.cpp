// armlog resim: re-runs the plant node's core (arm::plant::PlantCore, plant/node/plant_core.hpp:
// the Plant, the CommandGate, sim controls and the state fill, no bus) in lockstep on the
// commands and sim controls of a log and compares every state it produces with the logged one,
// byte for byte, naming the first differing field. The core is the node's own, so a resim's
// states are the node's by construction; the node's byte checks and decoding are repeated here
// (the shared wire_check functions and messages::decode), and sim time stands for the node's
// wall clock (lockstep reads it only for the session-hold timeout and check 8's liveness).
#include <fmt/format.h>
#include <fmt/ostream.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <deque>
#include <memory>
#include <optional>

#include "arm/launch/scenario.hpp"
#include "arm/messages/decode.hpp"
#include "arm/model/loaders.hpp"
#include "arm/plant/plant.hpp"
#include "arm/plant/plant_options.hpp"
#include "arm_msgs/arm_command_t.hpp"
#include "arm_msgs/arm_state_t.hpp"
#include "arm_msgs/sim_control_t.hpp"
#include "commands.hpp"
#include "common.hpp"
#include "plant_core.hpp"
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

// PlantNode's lockstep behaviour without the bus: messages in, encoded states out.
class LockstepPlant final : public plant::PlantPublisher {
 public:
  LockstepPlant(const model::RobotDescription& robot, const plant::PlantOptions& options,
                const std::vector<plant::ObstacleEvent>& obstacle_events, const std::string& prefix,
                std::int64_t session, std::int64_t nonce, const Eigen::VectorXd& q0,
                const std::string& q0_origin) {
    plant::PlantCoreOptions o;
    o.clock = plant::ClockMode::kLockstep;
    o.obstacle_events = obstacle_events;
    o.sender_id = session;
    o.initial_q.assign(q0.data(), q0.data() + q0.size());
    o.initial_q_origin = q0_origin;
    o.log = nullptr;  // a failure is reported from core().error()
    plant::PlantClocks clocks;
    clocks.steady = [this] { return core_->plant().time(); };
    clocks.utime = [this] {
      return std::llround(static_cast<double>(core_->plant().step_count()) * core_->plant().dt() *
                          1e6);
    };
    core_ = std::make_unique<plant::PlantCore>(
        robot, options, o,
        plant::PlantCoreChannels{prefix + "/ARM_COMMAND", prefix + "/SIM_CONTROL",
                                 prefix + "/ARM_OBJECTIVE"},
        std::move(clocks), *this, nonce);
  }

  LockstepPlant(const LockstepPlant&) = delete;  // the clocks hold `this`
  LockstepPlant& operator=(const LockstepPlant&) = delete;

  /// The first state (PlantNode::begin_lockstep publishes it after draining the queue).
  void start() {
    started_ = true;
    (void)core_->publish_state();  // a failure is in failed()
  }

  void on_command(const std::uint8_t* data, int size) {
    if (auto bad = plant::command_counts_problem(data, size, arm_msgs::arm_command_t::getHash())) {
      core_->command_undecodable(*bad);
    } else {
      std::string why;
      const auto msg = messages::decode<arm_msgs::arm_command_t>(data, size, &why);
      if (msg) {
        core_->command(*msg);
      } else {
        core_->command_undecodable(why);
      }
    }
    advance();
  }

  void on_sim_control(const std::uint8_t* data, int size) {
    if (auto bad = plant::sim_control_counts_problem(data, size, sim_control_t::getHash())) {
      core_->sim_control_undecodable(*bad);
    } else {
      std::string why;
      const auto msg = messages::decode<sim_control_t>(data, size, &why);
      if (msg) {
        core_->sim_control(*msg);
      } else {
        core_->sim_control_undecodable(why);
      }
    }
    advance();
  }

  /// States produced and not yet taken, oldest first.
  std::deque<std::vector<std::uint8_t>>& produced() { return produced_; }
  [[nodiscard]] const plant::PlantCore& core() const { return *core_; }
  [[nodiscard]] double time() const { return core_->plant().time(); }

  // PlantPublisher: keep the encoded states; refusals and payloads are not compared.
  bool state(const arm_state_t& s) override {
    std::vector<std::uint8_t> bytes(static_cast<std::size_t>(s.getEncodedSize()));
    if (s.encode(bytes.data(), 0, static_cast<int>(bytes.size())) != static_cast<int>(bytes.size()))
      return false;
    produced_.push_back(std::move(bytes));
    return true;
  }
  void state_again() override {}
  void payload(const arm_msgs::plant_payload_t& /*m*/) override {}
  void refusal(const arm_msgs::refusal_t& /*m*/) override {}

 private:
  // What PlantNode::poll_lockstep does after each message it handles.
  void advance() {
    if (started_) (void)core_->step_if_answered();  // a failure is in failed()
  }

  std::unique_ptr<plant::PlantCore> core_;
  std::deque<std::vector<std::uint8_t>> produced_;
  bool started_ = false;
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
  std::vector<plant::ObstacleEvent> obstacle_events;
  if (!o.scenario.empty()) {
    try {
      plant_options = plant::load_plant_options(o.scenario, "plant");
      // The plant's obstacles come from the scenario's objective and task events, as arm-plant
      // and arm-sim give them to it (launch/scenario): those in force at t = 0 and the later
      // changes (a lockstep plant takes no obstacles from the bus).
      const launch::Scenario s = launch::load_scenario(o.scenario, o.robots_dir, o.robot);
      plant_options.contact.obstacles = s.plant.contact.obstacles;
      obstacle_events = launch::plant_obstacle_events(s);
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
            std::string q0_origin = "--initial-q";
            if (!o.initial_q.empty()) {
              if (static_cast<int>(o.initial_q.size()) != n)
                throw InputError(
                    fmt::format("--initial-q has {} entries but robot '{}' has {} joints",
                                o.initial_q.size(), robot.model.name, n));
              q0 = Eigen::Map<const Eigen::VectorXd>(o.initial_q.data(), n);
            } else {
              q0 = Eigen::Map<const Eigen::VectorXd>(s->q.data(), n);
              q0_origin = "the log's first state: q";
            }
            session = s->sender_id;
            nonce = s->session_nonce;
            try {
              sim.emplace(robot, plant_options, obstacle_events, prefix, session, nonce, q0,
                          q0_origin);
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
          if (queue.empty() && sim->core().failed()) {
            return fail(
                e, seq,
                fmt::format("resim has no state seq {}: its plant stopped after state {}: {}", seq,
                            sim->core().state_seq(), sim->core().error()));
          }
          if (queue.empty()) {
            return fail(e, seq,
                        fmt::format("resim has no state seq {}: it is still waiting for an "
                                    "accepted answer to state {}{}",
                                    seq, sim->core().state_seq(),
                                    sim->core().last_refusal().empty()
                                        ? " (the log holds no command answering it)"
                                        : " (it refused: " + sim->core().last_refusal() + ")"));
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
      "identical; commands applied {}, refused {}){}{}{}\n",
      compared, session, ch_state, resends, sim->core().summary().commands_applied,
      sim->core().summary().commands_refused,
      extra > 0 ? fmt::format("; {} state(s) produced past the end of the log, not compared", extra)
                : "",
      other_sessions > 0
          ? fmt::format("; {} states of other plant sessions ignored", other_sessions)
          : "",
      sim->core().failed() ? "; then the plant stopped as the node does: " + sim->core().error()
                           : "");
  return report_damage(r, o.skip_damaged, err, malformed);
}

}  // namespace arm::armlog
