// armlog replay-controller: feeds the logged states (and references) of a log to a control law
// offline, through the same LawSwitch the controller node uses, and diffs its commands against
// the logged ones.
//
// The state and reference handling mirrors controller/node/controller_node.cpp
// (ControllerNode::on_state, on_reference); the sampling itself is the shared
// controller::sample_trajectory.
#include <fmt/format.h>
#include <fmt/ostream.h>
#include <fmt/ranges.h>

#include <cmath>
#include <limits>
#include <map>
#include <optional>

#include "arm/controller/law_switch.hpp"
#include "arm/controller/reference_trajectory.hpp"
#include "arm/controller/registry.hpp"
#include "arm/messages/decode.hpp"
#include "arm/model/loaders.hpp"
#include "arm_msgs/arm_command_t.hpp"
#include "arm_msgs/arm_state_t.hpp"
#include "arm_msgs/reference_trajectory_t.hpp"
#include "commands.hpp"
#include "common.hpp"

namespace arm::armlog {

namespace {

using arm_msgs::reference_trajectory_t;
using controller::JointState;
using controller::Reference;

using Knot = controller::TrajectoryKnot;

// The node's reference handling: a set point without a trajectory, else the shared sampler
// (controller::sample_trajectory, the function the node calls) from the trajectory's start.
struct Sampler {
  int n = 0;
  Eigen::VectorXd set_point;
  std::int64_t sender = 0, id = 0, start_utime = 0;
  std::int32_t version = -1;
  std::vector<Knot> knots;
  controller::Interpolation interpolation = controller::Interpolation::kHold;

  Reference at(std::int64_t utime) {
    Reference ref;
    if (knots.empty()) {
      ref.q = set_point;
      ref.qd = Eigen::VectorXd::Zero(n);
      ref.qdd = Eigen::VectorXd::Zero(n);
      return ref;
    }
    if (start_utime == 0) start_utime = utime;
    const double t = static_cast<double>(utime - start_utime) * 1e-6;
    return controller::sample_trajectory(knots, interpolation, t);
  }

  void offer(const reference_trajectory_t& m, const model::Model& model) {
    if (m.sender_id <= 0 || m.trajectory_id <= 0 || m.version < 0 || m.num_joints != n) return;
    for (int i = 0; i < n; ++i) {
      if (m.joint_names[static_cast<std::size_t>(i)] != model.bodies[i].joint.name) return;
    }
    if (m.interpolation < reference_trajectory_t::INTERP_HOLD ||
        m.interpolation > reference_trajectory_t::INTERP_QUINTIC || m.num_knots < 1)
      return;
    std::vector<Knot> ks;
    for (const auto& src : m.knots) {
      if (src.num_joints != n) return;
      Knot k;
      k.t = src.t;
      k.q = Eigen::Map<const Eigen::VectorXd>(src.q.data(), n);
      k.qd = Eigen::Map<const Eigen::VectorXd>(src.qd.data(), n);
      k.qdd = Eigen::Map<const Eigen::VectorXd>(src.qdd.data(), n);
      if (m.interpolation == reference_trajectory_t::INTERP_HOLD) {
        k.qd.setZero();
        k.qdd.setZero();
      }
      if (!std::isfinite(k.t) || !k.q.allFinite() || !k.qd.allFinite() || !k.qdd.allFinite())
        return;
      if (!ks.empty() && !(k.t > ks.back().t)) return;
      ks.push_back(std::move(k));
    }
    if (m.sender_id == sender && m.trajectory_id == id && m.version <= version) return;
    sender = m.sender_id;
    id = m.trajectory_id;
    version = m.version;
    start_utime = m.start_utime;
    interpolation = static_cast<controller::Interpolation>(m.interpolation);
    knots = std::move(ks);
  }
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
  const auto& registry = controller::default_registry();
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
  controller::LawSwitch sw(registry, context, o.max_torque_jump);
  Sampler sampler;
  sampler.n = n;
  if (!o.set_point.empty()) {
    if (static_cast<int>(o.set_point.size()) != n)
      throw InputError(fmt::format("--set-point has {} entries but robot '{}' has {} joints",
                                   o.set_point.size(), robot.model.name, n));
    sampler.set_point = Eigen::Map<const Eigen::VectorXd>(o.set_point.data(), n);
  }

  std::string prefix = o.prefix;
  bool have_state = false;
  std::int64_t plant_session = 0, plant_nonce = 0, state_seq = -1;
  std::map<std::int64_t, Eigen::VectorXd> replayed;  // state seq -> command of the law
  JointState state;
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
          if (const auto m = messages::decode<reference_trajectory_t>(e.data.data(), size))
            sampler.offer(*m, robot.model);
          return true;
        }
        if (c.type->name == "arm_state_t") {
          const auto s = messages::decode<arm_msgs::arm_state_t>(e.data.data(), size);
          if (!s || s->num_joints != n) return true;
          for (int i = 0; i < n; ++i) {
            const auto k = static_cast<std::size_t>(i);
            if (!std::isfinite(s->q[k]) || !std::isfinite(s->qd[k])) return true;
          }
          if (have_state && s->sender_id == plant_session && s->session_nonce == plant_nonce &&
              s->seq <= state_seq)
            return true;
          state.time = static_cast<double>(s->utime) * 1e-6;
          state.q = Eigen::Map<const Eigen::VectorXd>(s->q.data(), n);
          state.qd = Eigen::Map<const Eigen::VectorXd>(s->qd.data(), n);
          state_seq = s->seq;
          plant_session = s->sender_id;
          plant_nonce = s->session_nonce;
          const Reference ref = [&] {
            if (!have_state && sampler.set_point.size() == 0) sampler.set_point = state.q;
            return sampler.at(s->utime);
          }();
          if (!have_state) {
            have_state = true;
            const auto accepted = sw.request(o.law, o.gains, state, ref);
            if (!accepted.accepted)
              throw InputError(
                  fmt::format("--law {} refused at the first state: {}", o.law, accepted.reason));
          }
          replayed[state_seq] = sw.compute(state, ref);
          while (replayed.size() > 64) replayed.erase(replayed.begin());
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
          const auto it = replayed.find(m->state_seq);
          if (it == replayed.end() || m->state_sender_id != plant_session ||
              m->state_nonce != plant_nonce || static_cast<int>(m->value.size()) != n) {
            ++unmatched;
            return true;
          }
          ++compared;
          bool same = true;
          for (int j = 0; j < n; ++j) {
            const double logged = m->value[static_cast<std::size_t>(j)];
            const double mine = it->second[j];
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
