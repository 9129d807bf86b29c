#include "log_maker.hpp"

#include <filesystem>
#include <fstream>
#include <functional>
#include <lcm/lcm-cpp.hpp>
#include <stdexcept>

#include "arm/messages/decode.hpp"
#include "arm/model/loaders.hpp"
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

}  // namespace arm::armlog::test
