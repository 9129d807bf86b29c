#include "log_maker.hpp"

#include <filesystem>
#include <fstream>
#include <functional>
#include <lcm/lcm-cpp.hpp>
#include <stdexcept>

#include "arm/messages/decode.hpp"
#include "arm/model/dynamics.hpp"
#include "arm/model/loaders.hpp"
#include "arm/model/parameters.hpp"
#include "arm/plant/plant_options.hpp"
#include "arm_msgs/arm_command_t.hpp"
#include "arm_msgs/arm_state_t.hpp"
#include "arm_msgs/controller_select_t.hpp"
#include "arm_msgs/reference_trajectory_t.hpp"
#include "arm_msgs/refusal_t.hpp"
#include "arm_msgs/sim_control_t.hpp"

namespace arm::armlog::test {

namespace {

const char* kScenario = R"(# the plant of tests/armlog's recorded run
plant:
  dt: 0.001
  motors: true
  flexible: false
  friction: true
  saturation: true
  joint_limits: true
  fallback: {kp: 30.0, kd: 3.0, gravity: true}
)";

struct Recorder {
  lcm::LogFile full;
  lcm::LogFile dropped;
  RecordedRun& run;
  std::uint64_t offset = 0;
  std::int64_t new_states = 0, last_state_seq = -1;

  Recorder(const std::string& a, const std::string& b, RecordedRun& r)
      : full(a, "w"), dropped(b, "w"), run(r) {
    if (!full.good() || !dropped.good()) throw std::runtime_error("cannot write the test logs");
  }
  void on_message(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
    lcm::LogEvent e{};
    e.timestamp = rbuf->recv_utime;
    e.channel = channel;
    e.datalen = static_cast<std::int32_t>(rbuf->data_size);
    e.data = rbuf->data;
    full.writeEvent(&e);
    run.event_offsets.push_back(offset);
    run.event_channels.push_back(channel);
    offset += 28 + channel.size() + rbuf->data_size;
    bool drop = false;
    if (channel == std::string(kPrefix) + "/ARM_STATE") {
      const auto s =
          messages::decode<arm_msgs::arm_state_t>(rbuf->data, static_cast<int>(rbuf->data_size));
      if (s && s->seq != last_state_seq) {
        last_state_seq = s->seq;
        drop = ++new_states % kDropEvery == 0;
      }
    }
    if (drop) {
      ++run.dropped;
    } else {
      dropped.writeEvent(&e);
    }
    if (channel == std::string(kPrefix) + "/REFUSAL") {
      const auto r =
          messages::decode<arm_msgs::refusal_t>(rbuf->data, static_cast<int>(rbuf->data_size));
      if (r && r->sender_id == kControllerSession) ++run.controller_refusals;
      if (r && r->sender_id == kPlantSession) ++run.plant_refusals;
    }
  }
};

// Encodes into a buffer of the encoded size (lcm::LCM::publish(channel, &msg) trips GCC 12's
// -Warray-bounds inside lcm_coretypes.h for small messages).
template <typename T>
void publish(lcm::LCM& lcm, const std::string& channel, const T& m) {
  std::vector<std::uint8_t> b(static_cast<std::size_t>(m.getEncodedSize()));
  if (m.encode(b.data(), 0, static_cast<int>(b.size())) != static_cast<int>(b.size()))
    throw std::runtime_error("encode failed");
  lcm.publish(channel, b.data(), static_cast<unsigned int>(b.size()));
}

}  // namespace

controller::ParameterValues pd_gravity_gains() {
  return {{"kp", {20.0, 10.0}}, {"kd", {3.0, 0.5}}};
}
controller::ParameterValues computed_torque_gains() { return {{"kp", {100.0}}, {"kd", {20.0}}}; }

RecordedRun record_run(const std::string& dir, double duration) {
  std::filesystem::create_directories(dir);
  RecordedRun run;
  run.log = dir + "/run.lcm";
  run.dropped_log = dir + "/run_dropped.lcm";
  run.scenario = dir + "/scenario.yaml";
  std::ofstream(run.scenario) << kScenario;

  lcm::LCM lcm("memq://");
  const auto robot =
      model::load_robot("planar_2link", {std::filesystem::path(ARM_SHARE_DIR) / "robots"});
  const plant::PlantOptions plant_options = plant::load_plant_options(run.scenario, "plant");

  plant::PlantNodeOptions po;
  po.prefix = kPrefix;
  po.clock = plant::ClockMode::kLockstep;
  po.duration = duration;
  po.sender_id = kPlantSession;
  po.resend_interval = 5.0;  // memq loses nothing: no re-sends
  po.log_refusals = false;
  plant::PlantNode plant(lcm, robot, plant_options, po);

  controller::ControllerNodeOptions co;
  co.prefix = kPrefix;
  co.clock = controller::ControllerClock::kLockstep;
  co.law = "pd_gravity";
  co.parameters = pd_gravity_gains();
  co.sender_id = kControllerSession;
  co.max_torque_jump = 1e9;  // the swap is there to be marked, not to be judged
  co.log = false;
  controller::ControllerNode controller(lcm, robot, co);

  Recorder recorder(run.log, run.dropped_log, run);
  lcm.subscribe(".*", &Recorder::on_message, &recorder);

  const std::string p = kPrefix;
  std::int64_t tool_seq_select = 0, tool_seq_sim = 0, tool_seq_command = 0;
  // The set point, before the first state.
  {
    arm_msgs::reference_trajectory_t m{};
    m.sender_id = kTool;
    m.seq = 0;
    m.trajectory_id = 1;
    m.interpolation = arm_msgs::reference_trajectory_t::INTERP_HOLD;
    m.num_joints = 2;
    m.joint_names = {"joint1", "joint2"};
    m.num_knots = 1;
    m.knots.resize(1);
    m.knots[0].num_joints = 2;
    m.knots[0].q = {0.8, -0.4};
    m.knots[0].qd = {0.0, 0.0};
    m.knots[0].qdd = {0.0, 0.0};
    publish(lcm, p + "/ARM_REFERENCE", m);
    ++run.tool_messages_reference;
  }
  auto sim = [&](int action, int steps) {
    arm_msgs::sim_control_t m{};
    m.sender_id = kTool;
    m.seq = tool_seq_sim++;
    m.request_id = m.seq + 1;
    m.action = action;
    m.step_count = steps;
    m.num_joints = 0;
    publish(lcm, p + "/SIM_CONTROL", m);
    ++run.tool_messages_sim;
  };
  auto select = [&](const std::string& law, const controller::ParameterValues& values) {
    arm_msgs::controller_select_t m{};
    m.sender_id = kTool;
    m.seq = tool_seq_select++;
    m.request_id = m.seq + 1;
    m.action = arm_msgs::controller_select_t::ACTION_SELECT;
    m.law_name = law;
    for (const auto& [name, vs] : values) {
      for (double v : vs) {
        m.param_names.push_back(name);
        m.param_values.push_back(v);
      }
    }
    m.num_params = static_cast<std::int32_t>(m.param_names.size());
    publish(lcm, p + "/CONTROLLER_SELECT", m);
    ++run.tool_messages_select;
  };
  struct Script {
    std::function<void(const arm_msgs::arm_state_t&)> f;
    std::int64_t last = -1;
    void on_state(const lcm::ReceiveBuffer* rbuf, const std::string&) {
      const auto s =
          messages::decode<arm_msgs::arm_state_t>(rbuf->data, static_cast<int>(rbuf->data_size));
      if (!s || s->seq == last) return;
      last = s->seq;
      f(*s);
    }
  } script;
  script.f = [&](const arm_msgs::arm_state_t& s) {
    if (s.seq == 100) {
      const std::uint8_t junk[7] = {1, 2, 3, 4, 5, 6, 7};
      lcm.publish(p + "/CONTROLLER_SELECT", junk, sizeof junk);
      ++run.tool_messages_select;
    }
    if (s.seq == 400) {
      sim(arm_msgs::sim_control_t::ACTION_PAUSE, 0);
      sim(arm_msgs::sim_control_t::ACTION_STEP, 2);
      sim(arm_msgs::sim_control_t::ACTION_RESUME, 0);
    }
    if (s.seq == kBadCommandAt) {
      arm_msgs::arm_command_t c{};
      c.sender_id = kTool;
      c.seq = tool_seq_command++;
      c.state_seq = s.seq;
      c.state_sender_id = s.sender_id;
      c.state_nonce = s.session_nonce;
      c.armed = 1;
      c.mode = arm_msgs::arm_command_t::MODE_TORQUE;
      c.num_joints = 3;
      c.value = {0.0, 0.0, 0.0};
      publish(lcm, p + "/ARM_COMMAND", c);
      ++run.tool_messages_command;
    }
    if (s.seq == kResetAt) sim(arm_msgs::sim_control_t::ACTION_RESET, 0);
    if (s.seq == kSwapAt) select("computed_torque", computed_torque_gains());
  };
  lcm.subscribe(p + "/ARM_STATE", &Script::on_state, &script);

  if (plant.run() != 0) throw std::runtime_error("the plant node failed");
  while (lcm.handleTimeout(0) > 0) {
  }
  run.event_offsets.push_back(recorder.offset);
  run.plant = plant.summary();
  run.controller = controller.counters();
  run.swaps = controller.law_switch().num_swaps();
  return run;
}

ViolationRun record_violation_run(const std::string& dir, Violating what, double duration) {
  std::filesystem::create_directories(dir);
  const bool wrong_model = what == Violating::kWrongModel;
  ViolationRun run;
  run.log = dir + (wrong_model ? "/wrong_model.lcm" : "/understated_speed.lcm");
  lcm::LCM lcm("memq://");
  const auto robot = model::load_robot(wrong_model ? "planar_2link" : "pendulum_1dof",
                                       {std::filesystem::path(ARM_SHARE_DIR) / "robots"});
  model::RobotDescription controller_robot = robot;
  if (wrong_model) {
    controller_robot.model =
        model::with_parameters(robot.model, 0.5 * model::parameters(robot.model));
  }

  plant::PlantOptions po;
  po.motors = false;
  po.friction = false;
  po.saturation = false;
  po.joint_limits = false;
  po.fallback.kp = 30.0;
  po.fallback.kd = 3.0;
  plant::PlantNodeOptions pno;
  pno.prefix = kPrefix;
  pno.clock = plant::ClockMode::kLockstep;
  pno.duration = duration;
  pno.sender_id = kPlantSession;
  pno.resend_interval = 5.0;
  pno.log_refusals = false;
  plant::PlantNode plant(lcm, robot, po, pno);

  controller::ControllerNodeOptions co;
  co.prefix = kPrefix;
  co.clock = controller::ControllerClock::kLockstep;
  co.sender_id = kControllerSession;
  co.log = false;
  if (wrong_model) {
    co.law = "computed_torque";
    co.parameters = computed_torque_gains();
  } else {
    // kp = M (natural frequency 1 rad/s), zeta = 0.7 sqrt(M), as the controller-node test.
    model::Data d(robot.model);
    const double m = model::mass_matrix(robot.model, d, Eigen::VectorXd::Zero(1))(0, 0);
    co.law = "pd_tracking";
    co.parameters = {{"kp", {m}}, {"kd", {1.4 * m}}};
    co.envelope_domain = 50.0;
  }
  controller::ControllerNode controller(lcm, controller_robot, co);

  struct OneLog {
    lcm::LogFile file;
    explicit OneLog(const std::string& path) : file(path, "w") {
      if (!file.good()) throw std::runtime_error("cannot write " + path);
    }
    void on_message(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
      lcm::LogEvent e{};
      e.timestamp = rbuf->recv_utime;
      e.channel = channel;
      e.datalen = static_cast<std::int32_t>(rbuf->data_size);
      e.data = rbuf->data;
      file.writeEvent(&e);
    }
  } recorder(run.log);
  lcm.subscribe(".*", &OneLog::on_message, &recorder);

  arm_msgs::reference_trajectory_t m{};
  m.sender_id = kTool;
  m.seq = 0;
  m.trajectory_id = 1;
  const int n = robot.model.dof();
  m.num_joints = n;
  for (int i = 0; i < n; ++i) m.joint_names.push_back(robot.model.bodies[i].joint.name);
  auto knot = [n](double t, std::vector<double> q, std::vector<double> qd,
                  std::vector<double> qdd) {
    arm_msgs::reference_knot_t k{};
    k.t = t;
    k.num_joints = n;
    k.q = std::move(q);
    k.qd = std::move(qd);
    k.qdd = std::move(qdd);
    return k;
  };
  if (wrong_model) {
    m.interpolation = arm_msgs::reference_trajectory_t::INTERP_HOLD;
    m.qd_norm_bound = 0.0;
    m.knots.push_back(knot(0.0, {1.0, -0.5}, {0.0, 0.0}, {0.0, 0.0}));
  } else {
    m.interpolation = arm_msgs::reference_trajectory_t::INTERP_CUBIC;
    m.qd_norm_bound = 0.1 / 30.0;  // the true bound is 0.5 x 0.2 = 0.1 rad/s
    for (int k = 0; k * 0.1 <= duration + 0.05; ++k) {
      const double t = 0.1 * k;
      m.knots.push_back(knot(t, {0.5 * std::sin(0.2 * t)}, {0.1 * std::cos(0.2 * t)},
                             {-0.02 * std::sin(0.2 * t)}));
    }
  }
  m.num_knots = static_cast<std::int32_t>(m.knots.size());
  publish(lcm, std::string(kPrefix) + "/ARM_REFERENCE", m);

  if (plant.run() != 0) throw std::runtime_error("the plant node failed");
  while (lcm.handleTimeout(0) > 0) {
  }
  run.violations = controller.counters().lyapunov_violations;
  run.reports = controller.counters().lyapunov_sent;
  return run;
}

}  // namespace arm::armlog::test
