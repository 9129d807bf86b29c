// Writes the fuzz seed corpus: valid encoded messages of every arm_msgs type for planar_2link
// (the robot the message harnesses check against), a short LCM log of them, and the shipped
// robot, URDF, DH and scenario files. Run from the build: fuzz_corpus_gen tests/fuzz/corpus
// (existing files of the same name are overwritten; crash-* reproducers are left alone).
#include <array>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <lcm/lcm-cpp.hpp>
#include <string>
#include <vector>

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
#include "arm_msgs/plant_payload_t.hpp"
#include "arm_msgs/provenance_t.hpp"
#include "arm_msgs/reference_knot_t.hpp"
#include "arm_msgs/reference_trajectory_t.hpp"
#include "arm_msgs/refusal_t.hpp"
#include "arm_msgs/sim_control_t.hpp"
#include "arm_msgs/stall_event_t.hpp"
#include "arm_msgs/supervisor_event_t.hpp"
#include "arm_msgs/task_objective_t.hpp"

namespace fs = std::filesystem;
using namespace arm_msgs;

namespace {

fs::path g_out;

struct LogEntry {
  std::string channel;
  std::vector<char> bytes;
};
std::vector<LogEntry> g_log;

template <typename T>
std::vector<char> encode(const T& m) {
  std::vector<char> buf(static_cast<std::size_t>(m.getEncodedSize()));
  m.encode(buf.data(), 0, static_cast<int>(buf.size()));
  return buf;
}

template <typename T>
void write(const T& m, const std::string& name, const char* channel = nullptr) {
  const fs::path dir = g_out / ("msg_" + std::string(T::getTypeName()));
  fs::create_directories(dir);
  const auto bytes = encode(m);
  std::ofstream(dir / (name + ".bin"), std::ios::binary)
      .write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (channel != nullptr) g_log.push_back({std::string("arm/") + channel, bytes});
}

void header(auto& m, std::int64_t seq) {
  m.utime = 1000000 + seq * 1000;
  m.sender_id = 4242;
  m.seq = seq;
}

const std::vector<std::string> kJoints = {"joint1", "joint2"};

// A link resting on an obstacle (a point of arm_state_t.contacts).
contact_t contact() {
  contact_t c{};
  c.link = 1;
  c.other_kind = contact_t::OTHER_OBSTACLE;
  c.other = 1;
  const double p[3] = {0.5, 0.0, 0.3}, n[3] = {-1.0, 0.0, 0.0}, f[3] = {-12.5, 0.0, 1.0};
  for (int i = 0; i < 3; ++i) c.position[i] = p[i], c.normal[i] = n[i], c.force[i] = f[i];
  c.depth = 1e-4;
  c.normal_force = 12.5;
  return c;
}

arm_state_t state() {
  arm_state_t s{};
  header(s, 3);
  s.session_nonce = 0x6e6f6e6365;
  s.sim_utime = s.utime;
  s.step_count = 3;
  s.last_command_seq = 2;
  s.last_command_sender_id = 77;
  s.applied_mode = arm_command_t::MODE_TORQUE;
  s.arm_flags = arm_state_t::ARM_FLAG_LOCKSTEP;
  s.num_commands_applied = 2;
  s.num_commands_refused = 0;
  s.num_watchdog_trips = 0;
  s.num_joints = 2;
  s.joint_names = kJoints;
  s.q = {0.1, -0.2};
  s.qd = {0.0, 0.5};
  s.motor_q = s.q;
  s.motor_qd = s.qd;
  s.tau_measured = {1.0, 2.0};
  s.tau_applied = {1.0, 2.0};
  s.voltage_applied = {0.5, 0.25};
  s.motor_current = {0.1, 0.2};
  s.joint_flags = {0, arm_state_t::JOINT_FLAG_TORQUE_SATURATED};
  s.num_contacts = 1;
  s.contacts = {contact()};
  return s;
}

arm_command_t command(bool armed, int mode) {
  arm_command_t c{};
  header(c, 4);
  c.sender_id = 77;
  c.state_seq = 3;
  c.state_sender_id = 4242;
  c.state_nonce = 0x6e6f6e6365;
  c.armed = armed ? 1 : 0;
  c.mode = mode;
  c.controller_name = "arm-controller";
  c.law_name = armed ? "pd_gravity" : "";
  c.num_joints = 2;
  c.value = {0.5, -1.5};
  return c;
}

obstacle_t sphere() {
  obstacle_t o{};
  o.id = 1;
  o.name = "ball";
  o.shape = obstacle_t::SHAPE_SPHERE;
  const double p[3] = {0.6, 0.3, 0.0}, q[4] = {1, 0, 0, 0}, d[3] = {0.1, 0, 0};
  for (int i = 0; i < 3; ++i) o.position[i] = p[i], o.dims[i] = d[i];
  for (int i = 0; i < 4; ++i) o.quaternion[i] = q[i];
  return o;
}

objective_term_t term(int kind, int space, std::vector<double> params) {
  objective_term_t t{};
  t.kind = kind;
  t.space = space;
  t.label = "term";
  t.weight = 2.0;
  t.num_params = static_cast<std::int32_t>(params.size());
  t.params = std::move(params);
  return t;
}

task_objective_t objective(std::vector<objective_term_t> terms, bool with_obstacle) {
  task_objective_t m{};
  header(m, 1);
  m.objective_id = 5;
  m.version = 0;
  m.plan_request_id = 0;
  m.goal_kind = task_objective_t::GOAL_TASK_POSITION;
  m.num_joints = 0;
  const double g[3] = {0.8, 0.4, 0.0}, q[4] = {1, 0, 0, 0};
  for (int i = 0; i < 3; ++i) m.goal_position[i] = g[i], m.tool_point[i] = 0.0;
  for (int i = 0; i < 4; ++i) m.goal_quaternion[i] = q[i];
  m.tool_link = "";
  m.num_obstacles = with_obstacle ? 1 : 0;
  if (with_obstacle) m.obstacles = {sphere()};
  m.num_terms = static_cast<std::int32_t>(terms.size());
  m.terms = std::move(terms);
  return m;
}

planner_request_t request(const std::string& method, int goal_kind) {
  planner_request_t r{};
  header(r, 2);
  r.request_id = 9;
  r.method = method;
  r.execute = 1;
  r.num_start_joints = 2;
  r.q_start = {0.1, 0.2};
  r.goal_kind = goal_kind;
  r.num_joints = goal_kind == planner_request_t::GOAL_JOINT ? 2 : 0;
  if (r.num_joints > 0) r.q_goal = {0.5, -0.5};
  const double g[3] = {0.8, 0.4, 0.0}, q[4] = {1, 0, 0, 0};
  for (int i = 0; i < 3; ++i) r.goal_position[i] = g[i], r.tool_point[i] = 0.0;
  for (int i = 0; i < 4; ++i) r.goal_quaternion[i] = q[i];
  r.tool_link = "";
  r.num_obstacles = 1;
  r.obstacles = {sphere()};
  r.num_params = 1;
  r.param_names = {"weight"};
  r.param_values = {10.0};
  r.time_limit = 1.0;
  return r;
}

reference_knot_t knot(double t, double q) {
  reference_knot_t k{};
  k.t = t;
  k.num_joints = 2;
  k.q = {q, -q};
  k.qd = {0.1, -0.1};
  k.qdd = {0.0, 0.0};
  return k;
}

void write_messages() {
  write(state(), "state", "ARM_STATE");
  write(command(true, arm_command_t::MODE_TORQUE), "torque", "ARM_COMMAND");
  write(command(true, arm_command_t::MODE_VOLTAGE), "voltage");
  write(command(false, arm_command_t::MODE_TORQUE), "disarmed");

  sim_control_t sc{};
  header(sc, 0);
  sc.request_id = 1;
  sc.action = sim_control_t::ACTION_PAUSE;
  sc.step_count = 0;
  sc.num_joints = 0;
  write(sc, "pause", "SIM_CONTROL");
  sc.action = sim_control_t::ACTION_SET_STATE;
  sc.num_joints = 2;
  sc.q = {0.3, 0.4};
  sc.qd = {0.0, 0.0};
  write(sc, "set_state");

  controller_select_t sel{};
  header(sel, 0);
  sel.request_id = 1;
  sel.action = controller_select_t::ACTION_SELECT;
  sel.law_name = "pd_gravity";
  sel.num_params = 3;
  sel.param_names = {"kp", "kd[0]", "kd[1]"};
  sel.param_values = {50.0, 5.0, 4.0};
  sel.apply_at_utime = 0;
  sel.extra_config = "";
  write(sel, "select", "CONTROLLER_SELECT");

  controller_status_t st{};
  header(st, 7);
  st.lifecycle_state = controller_status_t::STATE_ACTIVE;
  st.active_law = "pd_gravity";
  st.note = "";
  st.num_params = 1;
  st.param_names = {"kp"};
  st.param_values = {50.0};
  st.num_swaps = 1;
  st.num_refused = 0;
  st.last_refusal_reason = "";
  st.last_request_id = 1;
  st.last_request_sender_id = 4242;
  st.last_request_result = controller_status_t::RESULT_ACCEPTED;
  st.num_scheduled = 0;
  st.active_trajectory_id = 0;
  st.active_trajectory_version = -1;
  st.active_trajectory_start_utime = 0;
  st.active_objective_id = 0;
  st.active_objective_version = -1;
  st.num_cycles = 100;
  st.num_commands_sent = 100;
  st.num_states_missed = 0;
  st.num_inputs_refused = 0;
  st.last_state_seq = 99;
  st.v = 1.5;
  st.vdot = -0.5;
  st.compute_time_mean = 1e-6;
  st.compute_time_max = 2e-6;
  st.guard_state = controller_status_t::GUARD_TRIPPED;
  st.guard_law = "pd_gravity";
  st.guard_reason = "law computed_torque CERT_VIOLATED in 10 consecutive reports";
  st.guard_trip_utime = 99000;
  st.guard_num_joints = 2;
  st.guard_hold_q = {0.3, 0.4};
  write(st, "status", "CONTROLLER_STATUS");

  lyapunov_report_t ly{};
  header(ly, 8);
  ly.law_name = "pd_gravity";
  ly.citation = "Theorem 2";
  ly.state_seq = 99;
  ly.objective_id = 0;
  ly.trajectory_id = 0;
  ly.v_unit = "J";
  ly.v = 1.0;
  ly.vdot_measured = -0.1;
  ly.vdot_predicted = -0.1;
  ly.vdot_tolerance = 0.01;
  ly.error_norm = 0.2;
  ly.error_bound = 0.3;
  ly.decay_rate = 1.0;
  ly.ultimate_bound = 0.0;
  ly.num_joints = 2;
  ly.q_desired = {0.5, -0.25};
  ly.qd_desired = {0.0, 0.0};
  ly.status = 0;
  ly.reason = "";
  write(ly, "report", "LYAPUNOV");

  write(contact(), "contact");
  write(sphere(), "sphere");
  obstacle_t box = sphere();
  box.shape = obstacle_t::SHAPE_BOX;
  box.dims[1] = box.dims[2] = 0.2;
  write(box, "box");

  write(term(objective_term_t::TERM_ENDPOINT_QUADRATIC, objective_term_t::SPACE_TASK, {}),
        "endpoint");
  write(term(objective_term_t::TERM_OBSTACLE_FIRAS, objective_term_t::SPACE_TASK,
             {-1.0, 0.15, 0.005}),
        "firas");

  write(knot(0.5, 0.2), "knot");

  reference_trajectory_t tr{};
  header(tr, 0);
  tr.trajectory_id = 3;
  tr.version = 0;
  tr.plan_request_id = 0;
  tr.start_utime = 0;
  tr.interpolation = reference_trajectory_t::INTERP_CUBIC;
  tr.qd_norm_bound = -1.0;
  tr.num_joints = 2;
  tr.joint_names = kJoints;
  tr.num_knots = 2;
  tr.knots = {knot(0.0, 0.0), knot(1.0, 0.5)};
  write(tr, "cubic", "ARM_REFERENCE");

  refusal_t rf{};
  header(rf, 0);
  rf.node_name = "arm-plant";
  rf.channel = "arm/ARM_COMMAND";
  rf.type_name = "arm_command_t";
  rf.offending_sender_id = 77;
  rf.offending_seq = 4;
  rf.field = "value[1]";
  rf.reason_code = refusal_t::REASON_NOT_FINITE;
  rf.reason = "not finite";
  rf.num_refused = 1;
  write(rf, "refusal", "REFUSAL");

  stall_event_t se{};
  header(se, 0);
  se.reason_code = 1;
  se.reason = "gradient small far from the goal";
  se.law_name = "gradient";
  se.objective_id = 5;
  se.objective_version = 0;
  se.state_seq = 50;
  se.num_joints = 2;
  se.q = {0.1, 0.2};
  se.qd = {0.0, 0.0};
  se.objective_value = 1.0;
  se.gradient_norm = 1e-4;
  se.task_gradient_norm = 1e-4;
  se.velocity_norm = 1e-3;
  se.jacobian_sigma_min = 0.3;
  se.goal_error = 0.4;
  se.dwell_time = 0.5;
  write(se, "stall", "ARM_STALL");

  supervisor_event_t sv{};
  header(sv, 0);
  sv.event = 1;
  sv.from_mode = 1;
  sv.to_mode = 2;
  sv.reason = "stall";
  sv.law_name = "gradient";
  sv.select_request_id = 0;
  sv.objective_id = 5;
  sv.objective_version = 0;
  sv.trajectory_id = 0;
  sv.trajectory_version = -1;
  sv.stall_sender_id = 4242;
  sv.stall_seq = 0;
  sv.state_seq = 50;
  sv.goal_error = 0.4;
  sv.planning_time = 0.1;
  write(sv, "event", "SUPERVISOR");

  arm_msgs::plant_payload_t pp{};
  header(pp, 0);
  pp.sim_utime = 2000000;
  pp.request_id = 0;
  pp.request_sender_id = 0;
  pp.body = "link2";
  pp.mass = 1.0;
  pp.com[0] = 0.0;
  pp.com[1] = 0.0;
  pp.com[2] = -0.26;
  write(pp, "payload", "PLANT_PAYLOAD");

  arm_msgs::provenance_t pv{};
  header(pv, 0);
  pv.writer = "arm-logger";
  pv.run_mode = "arm-launch --netns, lockstep clock";
  pv.project_version = "0.1.0";
  pv.source_revision = "unknown";
  pv.build_type = "Release";
  pv.scenario_name = "pd_setpoint_pendulum";
  pv.scenario_path = "/launch/scenarios/pd_setpoint_pendulum.yaml";
  pv.scenario_sha256 = std::string(64, 'a');
  pv.scenario_text = "robot: pendulum_1dof\nduration: 1.0\n";
  pv.robot_name = "pendulum_1dof";
  pv.robot_path = "/launch/robots/pendulum_1dof.yaml";
  pv.robot_sha256 = std::string(64, 'b');
  pv.robot_text = "model: {urdf: pendulum_1dof.urdf}\n";
  pv.actuators_assumed = 0;
  pv.description_path = "/launch/robots/pendulum_1dof.urdf";
  pv.description_sha256 = std::string(64, 'c');
  write(pv, "provenance", "PROVENANCE");

  arm_msgs::arm_directory_t dir{};
  header(dir, 0);
  dir.round = 0;
  dir.num_arms = 2;
  dir.index = 1;
  dir.prefix = "pendulum_1dof_1";
  dir.lcm_url = "udpm://239.255.77.2:7669?ttl=0";
  dir.robot = "pendulum_1dof";
  dir.nodes = "arm-plant@demo,arm-controller@demo,arm-planner@demo";
  write(dir, "entry", "ARM_DIRECTORY");

  arm_msgs::parameter_estimate_t pe{};
  header(pe, 0);
  pe.law_name = "slotine_li";
  pe.state_seq = 100;
  pe.state_sender_id = 4242;
  pe.num_entries = 2;
  pe.names = {"link2.m", "link2.m_cx"};
  pe.units = {"kg", "kg m"};
  pe.estimate = {1.0, 0.1};
  pe.has_truth = 1;
  pe.truth = {1.5, 0.1};
  pe.adapted = {1, 1};
  pe.has_error_norm = 1;
  pe.error_norm = 0.5;
  pe.interventions = 0;
  pe.payload_mass = 0.5;
  write(pe, "estimate", "PARAMETER_ESTIMATE");

  plan_status_t ps{};
  header(ps, 0);
  ps.request_id = 9;
  ps.request_sender_id = 4242;
  ps.result = 0;
  ps.method = "objective";
  ps.reason = "";
  ps.time_spent = 0.01;
  ps.path_length = 0.0;
  ps.trajectory_duration = 0.0;
  ps.num_waypoints = 0;
  ps.executed = 1;
  ps.trajectory_id = 0;
  ps.trajectory_version = -1;
  ps.objective_id = 5;
  ps.objective_version = 0;
  write(ps, "status", "PLAN_STATUS");

  using T = objective_term_t;
  write(objective({term(T::TERM_ENDPOINT_QUADRATIC, T::SPACE_TASK, {})}, false), "endpoint",
        "ARM_OBJECTIVE");
  write(objective({term(T::TERM_ENDPOINT_QUADRATIC, T::SPACE_TASK, {}),
                   term(T::TERM_OBSTACLE_FIRAS, T::SPACE_TASK, {-1.0, 0.15, 0.005}),
                   term(T::TERM_JOINT_LIMIT, T::SPACE_JOINT, {0.2, 0.01})},
                  true),
        "endpoint_firas_limits");
  write(objective({term(T::TERM_NAVIGATION, T::SPACE_TASK, {4.0, 2.5, 0.0, 0.0, 0.0})}, true),
        "navigation");
  write(objective({term(T::TERM_IMPEDANCE, T::SPACE_TASK, {200, 200, 200, 20, 20, 20})}, false),
        "impedance");

  write(request("objective", planner_request_t::GOAL_TASK_POSITION), "objective",
        "PLANNER_REQUEST");
  write(request("navigation", planner_request_t::GOAL_TASK_POSITION), "navigation");
  write(request("rrtconnect", planner_request_t::GOAL_JOINT), "rrtconnect");
}

void write_log() {
  const fs::path dir = g_out / "log_reader";
  fs::create_directories(dir);
  const fs::path file = dir / "short.lcmlog";
  {
    lcm::LogFile log(file.string(), "w");
    std::int64_t n = 0;
    for (LogEntry& e : g_log) {
      lcm::LogEvent ev{};
      ev.eventnum = n;
      ev.timestamp = 1000000 + 1000 * n;
      ev.channel = e.channel;
      ev.datalen = static_cast<std::int32_t>(e.bytes.size());
      ev.data = e.bytes.data();
      log.writeEvent(&ev);
      ++n;
    }
  }
  std::printf("%s: %zu events\n", file.c_str(), g_log.size());
}

void copy_shipped() {
  const fs::path share(ARM_SHARE_DIR);
  auto copy = [](const fs::path& from, const std::string& harness) {
    fs::create_directories(g_out / harness);
    fs::copy_file(from, g_out / harness / from.filename(), fs::copy_options::overwrite_existing);
  };
  for (const auto& e : fs::directory_iterator(share / "robots")) {
    const std::string name = e.path().filename().string();
    if (e.path().extension() == ".urdf") copy(e.path(), "urdf");
    if (name.ends_with("_dh.yaml")) copy(e.path(), "dh_table");
    if (e.path().extension() == ".yaml" && !name.ends_with("_dh.yaml"))
      copy(e.path(), "robot_file");
  }
  for (const auto& e : fs::directory_iterator(share / "scenarios"))
    if (e.path().extension() == ".yaml") copy(e.path(), "scenario");
}

std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void write_text(const std::string& harness, const std::string& name, const std::string& text) {
  fs::create_directories(g_out / harness);
  std::ofstream(g_out / harness / name, std::ios::binary) << text;
}

std::string replace_once(std::string s, const std::string& from, const std::string& to) {
  const auto at = s.find(from);
  if (at == std::string::npos) {
    std::fprintf(stderr, "corpus_gen: '%s' not found\n", from.c_str());
    std::exit(1);
  }
  return s.replace(at, from.size(), to);
}

// Shapes that once crashed a tool or slipped through a loader, as seeds: the fuzzer mutates from
// them (a loop of other joints, another unreadable attribute, a huge length elsewhere).
void write_hostile() {
  const fs::path robots = fs::path(ARM_SHARE_DIR) / "robots";
  const std::string urdf = read_text(robots / "planar_2link.urdf");
  write_text("urdf", "hostile_loop.urdf",
             replace_once(urdf, "</robot>",
                          "<joint name=\"back\" type=\"revolute\"><parent link=\"link2\"/>"
                          "<child link=\"link1\"/><axis xyz=\"0 0 1\"/><limit lower=\"-1\" "
                          "upper=\"1\" velocity=\"1\" effort=\"1\"/></joint></robot>"));
  write_text("urdf", "hostile_mass_not_a_number.urdf",
             replace_once(urdf, "<mass value=\"6.5225\"/>", "<mass value=\"heavy\"/>"));
  write_text("urdf", "hostile_mass_overflow.urdf",
             replace_once(urdf, "<mass value=\"6.5225\"/>", "<mass value=\"1e999\"/>"));
  write_text("urdf", "hostile_inertia_not_a_number.urdf",
             replace_once(urdf, "ixx=\"", "ixx=\"abc\" old_ixx=\""));
  write_text("urdf", "hostile_negative_effort.urdf",
             replace_once(urdf, "effort=\"150.0\"", "effort=\"-150.0\""));
  const std::string dh = read_text(robots / "puma560_dh.yaml");
  write_text("dh_table", "hostile_negative_effort.yaml", replace_once(dh, "effort: ", "effort: -"));
  const std::string head = "robot: planar_2link\nclock: lockstep\nduration: 1.0\n";
  write_text("scenario", "hostile_name_path.yaml", head + "name: \"../../../../elsewhere/x\"\n");
  write_text("scenario", "hostile_duplicate_key.yaml",
             head + "controller:\n  law: pd_gravity\n  law: computed_torque\n");
  write_text("scenario", "hostile_initial_q_range.yaml", head + "initial_q: [0.1, 4.0]\n");
  // The short log with a huge data length in its middle (event 5), and cut inside event 3.
  const std::string log = read_text(g_out / "log_reader" / "short.lcmlog");
  std::vector<std::size_t> starts;
  for (std::size_t o = 0; o + 28 <= log.size();) {
    starts.push_back(o);
    auto be32 = [&](std::size_t at) {
      std::uint32_t v = 0;
      for (int i = 0; i < 4; ++i) v = (v << 8U) | static_cast<std::uint8_t>(log[at + i]);
      return v;
    };
    o += 28 + be32(o + 20) + be32(o + 24);
  }
  std::string huge = log;
  constexpr std::array<std::uint8_t, 4> kHugeLength = {0x7F, 0xFF, 0xFF, 0xF0};  // big-endian
  for (std::size_t i = 0; i < kHugeLength.size(); ++i)
    huge[starts.at(5) + 24 + i] = static_cast<char>(kHugeLength[i]);
  write_text("log_reader", "hostile_huge_length_middle.lcmlog", huge);
  write_text("log_reader", "hostile_cut.lcmlog", log.substr(0, starts.at(3) + 40));
  std::printf("hostile seeds written\n");
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s <corpus dir>\n", argv[0]);
    return 2;
  }
  g_out = argv[1];
  write_messages();
  write_log();
  copy_shipped();
  write_hostile();
  return 0;
}
