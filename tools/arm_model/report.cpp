#include "report.hpp"

#include <fmt/format.h>

#include <Eigen/Geometry>

#include "arm/model/kinematics.hpp"
#include "arm/model/parameters.hpp"

namespace arm::tools {

ModelReport compute_report(const model::RobotDescription& robot, const Eigen::VectorXd& q,
                           const Eigen::VectorXd& qd, const Eigen::VectorXd& qdd,
                           int bound_samples) {
  const model::Model& m = robot.model;
  model::check_joint_vector(m, q, "q");
  model::check_joint_vector(m, qd, "qd");
  model::check_joint_vector(m, qdd, "qdd");
  model::Data data(m);
  ModelReport r;
  r.robot = m.name;
  r.file = robot.file.string();
  r.actuators_assumed = robot.actuators_assumed;
  r.actuators = robot.actuators;
  r.q = q;
  r.qd = qd;
  r.qdd = qdd;
  for (std::size_t i = 0; i < m.frames.size(); ++i) {
    r.frames.emplace_back(m.frames[i].name, model::frame_pose(m, data, q, static_cast<int>(i)));
  }
  r.jacobian = model::end_effector_jacobian(m, data, q);
  r.jacobian_dot_qd = model::jacobian_dot_times_velocity(m, data, q, qd);
  r.mass = model::mass_matrix(m, data, q);
  r.coriolis = model::coriolis(m, data, q, qd);
  r.gravity = model::gravity(m, data, q);
  r.inverse_dynamics = model::inverse_dynamics(m, data, q, qd, qdd);
  r.kinetic = model::kinetic_energy(m, data, q, qd);
  r.potential = model::potential_energy(m, data, q);
  r.regressor = model::regressor(m, data, q, qd, qdd);
  if (bound_samples > 0) r.bounds = model::sample_inertia_bounds(m, bound_samples, 1);
  return r;
}

namespace {

nlohmann::json vec(const Eigen::VectorXd& v) {
  return std::vector<double>(v.data(), v.data() + v.size());
}

nlohmann::json mat(const Eigen::MatrixXd& m) {
  nlohmann::json rows = nlohmann::json::array();
  for (int i = 0; i < m.rows(); ++i) rows.push_back(vec(m.row(i).transpose()));
  return rows;
}

std::string text_vec(const Eigen::VectorXd& v) {
  std::string s;
  for (int i = 0; i < v.size(); ++i) s += fmt::format("{}{:12.6g}", i ? " " : "", v[i]);
  return s;
}

std::string text_mat(const Eigen::MatrixXd& m, const std::string& indent) {
  std::string s;
  for (int i = 0; i < m.rows(); ++i) s += indent + text_vec(m.row(i).transpose()) + "\n";
  return s;
}

}  // namespace

nlohmann::json to_json(const ModelReport& r) {
  nlohmann::json j;
  j["robot"] = r.robot;
  j["file"] = r.file;
  j["q"] = vec(r.q);
  j["qd"] = vec(r.qd);
  j["qdd"] = vec(r.qdd);
  nlohmann::json frames = nlohmann::json::array();
  for (const auto& [name, t] : r.frames) {
    const Eigen::Quaterniond quat(t.linear());
    frames.push_back({{"name", name},
                      {"position_m", vec(t.translation())},
                      {"quaternion_wxyz", {quat.w(), quat.x(), quat.y(), quat.z()}}});
  }
  j["frames"] = frames;
  j["jacobian"] = mat(r.jacobian);
  j["jacobian_dot_qd"] = vec(r.jacobian_dot_qd);
  j["mass_matrix"] = mat(r.mass);
  j["coriolis_B_qd_Nm"] = vec(r.coriolis);
  j["gravity_k_Nm"] = vec(r.gravity);
  j["inverse_dynamics_tau_Nm"] = vec(r.inverse_dynamics);
  j["kinetic_energy_J"] = r.kinetic;
  j["potential_energy_J"] = r.potential;
  j["regressor"] = mat(r.regressor);
  j["actuators_assumed"] = r.actuators_assumed;
  nlohmann::json actuators = nlohmann::json::array();
  for (const model::ActuatorSpec& a : r.actuators) {
    actuators.push_back({{"joint", a.joint},
                         {"gear_ratio", a.gear_ratio},
                         {"motor", a.motor.has_value()},
                         {"transmission", a.transmission.has_value()},
                         {"friction", a.friction.has_value()},
                         {"torque_limit_Nm", a.limits.torque ? nlohmann::json(*a.limits.torque)
                                                             : nlohmann::json(nullptr)}});
  }
  j["actuators"] = actuators;
  if (r.bounds) {
    j["inertia_bounds"] = {
        {"nu_M", r.bounds->smallest}, {"mu_M", r.bounds->largest}, {"samples", r.bounds->samples}};
  }
  return j;
}

std::string to_text(const ModelReport& r) {
  std::string s = fmt::format("robot {} ({})\n", r.robot, r.file);
  if (r.actuators_assumed) {
    s += "actuator data ASSUMED (a bare URDF: the defaults of model/README.md, \"A bare URDF as a "
         "robot\"; a robot file gives sourced ones)\n";
  }
  s += fmt::format("actuators{}:\n", r.actuators_assumed ? " (ASSUMED)" : " (from the robot file)");
  for (const model::ActuatorSpec& a : r.actuators) {
    s += fmt::format(
        "  {:<16} gear ratio {:g}, {}{}{}, torque limit {}\n", a.joint, a.gear_ratio,
        a.motor ? "motor" : "no motor (ideal torque source)",
        a.transmission ? ", elastic transmission" : "", a.friction ? ", friction" : "",
        a.limits.torque ? fmt::format("{:g} N m", *a.limits.torque) : std::string("none"));
  }
  s += fmt::format("q   [rad]      {}\nqd  [rad/s]    {}\nqdd [rad/s^2]  {}\n", text_vec(r.q),
                   text_vec(r.qd), text_vec(r.qdd));
  s += "\nframes in the base frame: position [m], quaternion w x y z\n";
  for (const auto& [name, t] : r.frames) {
    const Eigen::Quaterniond quat(t.linear());
    s += fmt::format("  {:<16} {}   {}\n", name, text_vec(t.translation()),
                     text_vec(Eigen::Vector4d(quat.w(), quat.x(), quat.y(), quat.z())));
  }
  s += "\nend-effector Jacobian J(q) (rows: vx vy vz [m/s], wx wy wz [rad/s]; base frame)\n";
  s += text_mat(r.jacobian, "  ");
  s += fmt::format("\nJ'(q,qd) qd  {}\n", text_vec(r.jacobian_dot_qd));
  s += "\ninertia matrix M(q) [kg m^2]\n" + text_mat(r.mass, "  ");
  s += fmt::format("\nB(q,qd) qd [N m]   {}\n", text_vec(r.coriolis));
  s += fmt::format("k(q) [N m]         {}\n", text_vec(r.gravity));
  s += fmt::format("tau = M qdd + B qd + k [N m]  {}\n", text_vec(r.inverse_dynamics));
  s +=
      fmt::format("\nkinetic energy {:.9g} J, potential energy {:.9g} J\n", r.kinetic, r.potential);
  s += fmt::format("\nregressor Y(q,qd,qdd), {} x {} (tau = Y p; 10 parameters per body)\n",
                   r.regressor.rows(), r.regressor.cols());
  s += text_mat(r.regressor, "  ");
  if (r.bounds) {
    s += fmt::format(
        "\ninertia bounds over {} sampled configurations: nu_M = {:.6g}, mu_M = {:.6g} "
        "kg m^2\n",
        r.bounds->samples, r.bounds->smallest, r.bounds->largest);
  }
  return s;
}

}  // namespace arm::tools
