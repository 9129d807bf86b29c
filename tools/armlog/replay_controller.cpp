// armlog replay-controller: feeds the logged states (and references) of a log to a control law
// offline, through the controller node's own core (controller::ControllerCore: the same state
// acceptance, reference in force, scheduling and LawSwitch the node runs, in lockstep on the
// states' time), and diffs its commands against the logged ones.
#include <fmt/format.h>
#include <fmt/ostream.h>
#include <fmt/ranges.h>

#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <utility>

#include "arm/controller/plugin_loader.hpp"
#include "arm/controller/registry.hpp"
#include "arm/messages/decode.hpp"
#include "arm/model/loaders.hpp"
#include "arm_msgs/arm_command_t.hpp"
#include "arm_msgs/arm_state_t.hpp"
#include "commands.hpp"
#include "common.hpp"
#include "controller_core.hpp"

namespace arm::armlog {

namespace {

// The core's commands by the state they answer (the last 64); every other output is dropped.
class CommandsByState final : public controller::ControllerPublisher {
 public:
  struct Answer {
    std::int64_t state_sender = 0, state_nonce = 0;
    Eigen::VectorXd tau;  // [N m] zero when the core answered unarmed
  };
  void command(const arm_msgs::arm_command_t& m) override {
    Answer& a = answers_[m.state_seq];
    a.state_sender = m.state_sender_id;
    a.state_nonce = m.state_nonce;
    a.tau = Eigen::Map<const Eigen::VectorXd>(m.value.data(),
                                              static_cast<Eigen::Index>(m.value.size()));
    while (answers_.size() > 64) answers_.erase(answers_.begin());
  }
  void command_again() override {}
  void status(const arm_msgs::controller_status_t& /*m*/) override {}
  void lyapunov(const arm_msgs::lyapunov_report_t& /*m*/) override {}
  void refusal(const arm_msgs::refusal_t& /*m*/) override {}
  void stall(const arm_msgs::stall_event_t& /*m*/) override {}
  void estimate(const arm_msgs::parameter_estimate_t& /*m*/) override {}
  [[nodiscard]] const Answer* find(std::int64_t state_seq) const {
    const auto it = answers_.find(state_seq);
    return it == answers_.end() ? nullptr : &it->second;
  }

 private:
  std::map<std::int64_t, Answer> answers_;
};

}  // namespace

int run_replay_controller(const ReplayOptions& o, std::ostream& out, std::ostream& err) {
  model::RobotDescription robot;
  try {
    robot = model::load_robot(o.robot, model::robot_search_path(o.robots_dir));
  } catch (const std::exception& e) {
    throw InputError(fmt::format("--robot {}: {}", o.robot, e.what()));
  }
  const int n = robot.model.dof();
  std::shared_ptr<const controller::Registry> with_plugins;
  if (!o.plugins.empty()) {
    try {
      with_plugins = controller::registry_with_plugins(o.plugins);
    } catch (const controller::PluginError& e) {
      throw InputError(fmt::format("--plugin: {}", e.what()));
    }
  }
  const auto& registry = with_plugins ? *with_plugins : controller::default_registry();
  if (!registry.contains(o.law)) {
    std::string known;
    known = fmt::format("{}", fmt::join(registry.names(), ", "));
    throw InputError(fmt::format("unknown law '{}' (--law); known laws: {}", o.law, known));
  }
  if (!(o.tolerance >= 0.0)) throw InputError("--tolerance must be >= 0 N m");
  controller::ControlContext context;
  context.model = robot.model;
  context.robot_model = robot.model;
  context.dt = o.dt;
  {
    auto probe = registry.create(o.law);
    const auto c = probe->configure(context, o.gains);
    if (!c.ok)
      throw InputError(fmt::format("--law {} with these --gain values: {}", o.law, c.reason));
  }
  if (!o.set_point.empty() && static_cast<int>(o.set_point.size()) != n) {
    throw InputError(fmt::format("--set-point has {} entries but robot '{}' has {} joints",
                                 o.set_point.size(), robot.model.name, n));
  }
  // The node's options for this law; lockstep, so that the core's clocks are the states' time.
  controller::ControllerNodeOptions copt;
  copt.clock = controller::ControllerClock::kLockstep;
  copt.law = o.law;
  copt.registry = with_plugins;
  copt.parameters = o.gains;
  copt.dt = o.dt;
  copt.max_torque_jump = o.max_torque_jump;
  copt.set_point = o.set_point;
  copt.sender_id = 1;  // the commands' own ids are not compared
  copt.log = false;
  copt.node_name = "replay-controller";
  CommandsByState answers;
  double now = 0.0;  // [s] the newest state's time: the core's steady clock (seq re-sync rule)
  std::unique_ptr<controller::ControllerCore> core;
  // References before the first state: the core is made once the prefix is known.
  std::vector<std::pair<std::string, std::vector<std::uint8_t>>> early_references;

  std::string prefix = o.prefix;
  bool have_state = false;
  std::int64_t compared = 0, identical = 0, unarmed = 0, other_law = 0, unmatched = 0;
  std::vector<double> max_diff(static_cast<std::size_t>(n), 0.0);
  std::string first_mismatch;
  MalformedSeen malformed;

  const ScanResult r = scan_log(
      o.log, ScanOptions{o.skip_damaged, "replay-controller", true},
      [&](const Event& e, const Classified& c) {
        if (!c.problem.empty()) {  // a state, command or reference of the arm it replays
          const TypeInfo* t = type_by_channel(e.channel);
          const bool consumed =
              t != nullptr && (t->name == "arm_state_t" || t->name == "arm_command_t" ||
                               t->name == "reference_trajectory_t");
          if (consumed && (prefix.empty() || e.channel.rfind(prefix + "/", 0) == 0))
            malformed.note(e, c);
          return true;
        }
        if (c.type == nullptr) return true;
        if (prefix.empty() && c.type->name == "arm_state_t")
          prefix = e.channel.substr(0, e.channel.size() - std::string("/ARM_STATE").size());
        if (prefix.empty()) {
          if (c.type->name != "reference_trajectory_t") return true;
        } else if (e.channel.rfind(prefix + "/", 0) != 0) {
          return true;
        }
        const int size = static_cast<int>(e.data.size());
        if (c.type->name == "reference_trajectory_t") {
          if (core) {
            core->on_reference(e.channel, e.data.data(), size);
          } else {
            early_references.emplace_back(e.channel, e.data);
          }
          return true;
        }
        if (c.type->name == "arm_state_t") {
          const auto s = messages::decode<arm_msgs::arm_state_t>(e.data.data(), size);
          if (!s) return true;
          if (!core) {
            copt.prefix = prefix;
            try {
              core = std::make_unique<controller::ControllerCore>(
                  robot, copt, answers, controller::ControllerClocks{[&now] { return now; }, {}});
            } catch (const std::invalid_argument& ex) {
              throw InputError(fmt::format("cannot run --law {}: {}", o.law, ex.what()));
            }
            for (const auto& [channel, bytes] : early_references)
              core->on_reference(channel, bytes.data(), static_cast<int>(bytes.size()));
            early_references.clear();
          }
          now = static_cast<double>(s->utime) * 1e-6;
          core->on_state(*s, e.channel, core->wall());
          if (!have_state && core->counters().cycles > 0) {
            have_state = true;
            const controller::LawSwitch& sw = core->law_switch();
            if (!sw.has_active() && !sw.has_pending())
              throw InputError(fmt::format("--law {} refused at the first state: {}", o.law,
                                           sw.last_refusal_reason()));
          }
          return true;
        }
        if (c.type->name == "arm_command_t") {
          const auto m = messages::decode<arm_msgs::arm_command_t>(e.data.data(), size);
          if (!m) return true;
          if (m->armed == 0) {
            ++unarmed;
            return true;
          }
          if (m->law_name != o.law) {
            ++other_law;
            return true;
          }
          const CommandsByState::Answer* mine_of = answers.find(m->state_seq);
          if (mine_of == nullptr || m->state_sender_id != mine_of->state_sender ||
              m->state_nonce != mine_of->state_nonce || static_cast<int>(m->value.size()) != n) {
            ++unmatched;
            return true;
          }
          ++compared;
          bool same = true;
          for (int j = 0; j < n; ++j) {
            const double logged = m->value[static_cast<std::size_t>(j)];
            const double mine = mine_of->tau[j];
            const double d = std::abs(logged - mine);
            same = same && logged == mine;
            auto& mx = max_diff[static_cast<std::size_t>(j)];
            if (!(d <= mx)) mx = d;  // NaN propagates
            if (first_mismatch.empty() && !(d <= o.tolerance)) {
              first_mismatch = fmt::format(
                  "first mismatch at event #{} (byte offset {}), command seq {} answering state "
                  "{}, joint {}: logged {} N m, replayed {} N m, |difference| {} > tolerance {}",
                  e.index, e.offset, m->seq, m->state_seq, j, to_text(logged), to_text(mine),
                  to_text(d), o.tolerance);
            }
          }
          if (same) ++identical;
        }
        return true;
      },
      err);

  // Damage first: a log damaged before its first state has no state because of the damage.
  const int damage = report_damage(r, o.skip_damaged, err, malformed);
  if ((!have_state || compared == 0) && damage != kExitOk) {
    fmt::print(err, "armlog: replay-controller: nothing to compare before the damage\n");
    return damage;
  }
  if (!have_state) throw InputError(fmt::format("no ARM_STATE in '{}' to feed the law", o.log));
  if (compared == 0) {
    throw InputError(fmt::format(
        "no armed command of law '{}' in '{}' to compare ({} unarmed, {} of other laws)", o.law,
        o.log, unarmed, other_law));
  }
  std::string diffs;
  for (double d : max_diff) {
    if (!diffs.empty()) diffs += ", ";
    diffs += to_text(d);
  }
  fmt::print(out,
             "replay-controller: law {} on {}: {} commands compared, {} bit-identical; max "
             "|logged - replayed| per joint [N m]: {}; not compared: {} unarmed, {} of other laws, "
             "{} without a matching state\n",
             o.law, prefix, compared, identical, diffs, unarmed, other_law, unmatched);
  if (!first_mismatch.empty()) {
    fmt::print(out, "replay-controller: {}\n", first_mismatch);
    return kExitMismatch;
  }
  return damage;
}

}  // namespace arm::armlog
