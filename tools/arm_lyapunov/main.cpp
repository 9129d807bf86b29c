// arm-lyapunov: Koditschek (1987)'s Lyapunov constants and envelope for a robot, a law and its
// gains, in text or JSON, and optionally a simulation on the plant library that measures the error
// against the envelope. Any other law (a built-in one, or a plugin's with --plugin) is judged by
// its own certificate: the envelope its envelope() gives, and its Lyapunov function at the start.
//   arm-lyapunov pendulum_1dof --law pd_setpoint --gain kp=9.2e-4 --gain kd=6.7e-4 --delta0 0.05
//   arm-lyapunov planar_2link --law pd_tracking --gain kp=0.074 --gain kd=0.27 --amplitude 0.001
//       --rate 0.2 --e0 0.02 --domain 1 --simulate 20 --json
//   arm-lyapunov planar_2link --plugin ./libbounded_spring_pd.so --law bounded_spring_pd
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "arm/controller/pendulum_pd_bound.hpp"
#include "arm/controller/registry.hpp"
#include "arm/controller/tracking_envelope.hpp"
#include "arm/launch/scenario.hpp"
#include "arm/messages/command_line.hpp"
#include "arm/model/dynamics.hpp"
#include "arm/model/loaders.hpp"
#include "arm/plant/plant.hpp"
#include "plugin_option.hpp"

namespace {

using arm::controller::Envelope;
using nlohmann::json;

struct Options {
  std::string robot, dir, law;
  std::vector<std::string> gains, plugins;
  double delta0 = 0.0, e0 = 0.1, domain = 1.0, amplitude = 0.0, rate = 0.0, simulate = 0.0;
  int samples = 2000;
  bool json = false;
};

double scalar_gain(const arm::controller::ParameterValues& v, const char* name) {
  const auto it = v.find(name);
  if (it == v.end() || it->second.size() != 1)
    throw std::invalid_argument(fmt::format("give --gain {}=<value> (one scalar)", name));
  return it->second[0];
}

// The reference's centre q0: mid-range where a joint has limits, else 0.
Eigen::VectorXd reference_centre(const arm::model::Model& model) {
  const int n = model.dof();
  Eigen::VectorXd q0 = Eigen::VectorXd::Zero(n);
  for (int i = 0; i < n; ++i) {
    const auto& j = model.bodies[static_cast<std::size_t>(i)].joint;
    q0[i] = std::isfinite(j.lower) && std::isfinite(j.upper) ? 0.5 * (j.lower + j.upper) : 0.0;
  }
  return q0;
}

// The start: q0 + e0 / sqrt(n) on every joint (|e(0)| = e0 over all joints), at rest.
Eigen::VectorXd start_q(const arm::model::Model& model, double e0) {
  const int n = model.dof();
  return reference_centre(model) +
         Eigen::VectorXd::Constant(n, e0 / std::sqrt(static_cast<double>(n)));
}

// delta_0 of Theorem 4, the bound on |q_r'| [rad/s]: --delta0, else that of the reference sine
// (amplitude x rate on each of the n joints).
double reference_speed_bound(const Options& o, int n) {
  return o.delta0 > 0.0 ? o.delta0 : o.amplitude * o.rate * std::sqrt(static_cast<double>(n));
}

// Runs the law on the rigid plant from the start at rest, reference q0 + A sin(W t), and returns
// the largest |e(t)| / envelope(t) and the largest |e| over the last half.
std::pair<double, double> simulate(const arm::model::RobotDescription& robot,
                                   arm::controller::ControlLaw& law, const Options& o,
                                   const Envelope& env) {
  const int n = robot.model.dof();
  arm::plant::PlantOptions po;
  po.motors = po.friction = po.saturation = po.joint_limits = false;
  arm::plant::Plant plant(robot, po);
  const Eigen::VectorXd q0 = reference_centre(robot.model);
  plant.set_state(start_q(robot.model, o.e0), Eigen::VectorXd::Zero(n));
  double worst = 0.0, late = 0.0;
  const auto steps = static_cast<long>(std::llround(o.simulate / plant.dt()));
  for (long k = 0; k <= steps; ++k) {
    const auto& y = plant.measurement();
    const double t = static_cast<double>(k) * plant.dt();
    arm::controller::Reference r;
    r.q = q0 + Eigen::VectorXd::Constant(n, o.amplitude * std::sin(o.rate * t));
    r.qd = Eigen::VectorXd::Zero(n);
    r.qdd = Eigen::VectorXd::Zero(n);
    const arm::controller::JointState s{t, y.q, y.qd};
    if (k == 0) law.activate(s, r);
    const double e = std::sqrt((y.q - r.q).squaredNorm() + y.qd.squaredNorm());
    worst = std::max(worst, e / env.at(t));
    if (t >= 0.5 * o.simulate) late = std::max(late, e);
    if (k < steps) plant.step({arm::plant::InputMode::kTorque, law.compute(s, r)});
  }
  return {worst, late};
}

// Any other law: the envelope its own envelope() gives (Theorem 2 / Theorem 4 style), and its
// Lyapunov function at the start, as the law evaluates it.
void own_certificate(arm::controller::ControlLaw& law, const arm::model::Model& model,
                     const Options& o, json& out, Envelope& env, bool& valid, std::string& reason,
                     std::string& text) {
  const int n = model.dof();
  const Eigen::VectorXd q0 = reference_centre(model);
  const arm::controller::JointState s{0.0, start_q(model, o.e0), Eigen::VectorXd::Zero(n)};
  arm::controller::Reference r;
  r.q = q0;
  r.qd = Eigen::VectorXd::Zero(n);
  r.qdd = Eigen::VectorXd::Zero(n);
  law.activate(s, r);
  const auto v = law.lyapunov(s, r);
  out["equation"] = law.equation();
  out["lyapunov"] = {{"value", v.value},
                     {"unit", v.unit},
                     {"derivative", v.derivative ? json(*v.derivative + 0.0) : json(nullptr)},
                     {"certified", v.certified},
                     {"reason", v.reason},
                     {"equation", v.equation}};
  text = fmt::format("{} ({}): {}\n", law.name(), law.equation(), law.description());
  text += fmt::format(
      "at the start (|e(0)| = {:.4g}, at rest): V = {:.6g} {}{}, {}{} ({})\n", o.e0, v.value,
      v.unit, v.derivative ? fmt::format(", V' = {:.6g} {}/s", *v.derivative + 0.0, v.unit) : "",
      v.certified ? "certified" : "not certified", v.reason.empty() ? "" : ": " + v.reason,
      v.equation);
  arm::controller::EnvelopeRequest request;
  request.e0_norm = o.e0;
  request.reference_speed_bound = reference_speed_bound(o, n);
  request.disturbance_bound = o.delta0;
  request.domain_radius = o.domain;
  const auto e = law.envelope(request);
  if (!e) {
    reason = fmt::format(
        "law '{}' gives no error envelope (ControlLaw::envelope); arm-lyapunov's own bounds are "
        "pd_setpoint's (eq. 8) and pd_tracking's (Theorem 4)",
        law.name());
    out["cites"] = v.equation;
    out["envelope"] = nullptr;
    return;
  }
  valid = e->valid;
  reason = e->reason;
  env.decay_rate = e->decay_rate;
  env.chi = e->chi;
  env.ultimate = e->ultimate;
  out["cites"] = e->equation;
}

int run(const Options& o, const arm::controller::Registry& registry) {
  const auto robot = arm::model::load_robot(o.robot, arm::model::robot_search_path(o.dir));
  const int n = robot.model.dof();
  arm::controller::ParameterValues values;
  for (const auto& g : o.gains) {
    const std::string bad = arm::launch::parse_gain(g, values);
    if (!bad.empty()) throw std::invalid_argument("--" + bad);
  }
  if (!registry.contains(o.law)) {
    throw std::invalid_argument(
        fmt::format("--law: unknown law '{}'; known laws: {} (a plugin's law needs its --plugin)",
                    o.law, fmt::join(registry.names(), ", ")));
  }
  auto law = registry.create(o.law);
  arm::controller::ControlContext c;
  c.model = robot.model;
  c.robot_model = robot.model;
  const auto configured = law->configure(c, values);
  if (!configured.ok)
    throw std::invalid_argument(fmt::format("--law {}: {}", o.law, configured.reason));

  json out{{"robot", robot.model.name}, {"law", o.law}};
  Envelope env;
  bool valid = false;
  std::string reason, text;
  const bool ours = o.law == "pd_setpoint" || o.law == "pd_tracking";
  double kp = 0.0, kd = 0.0, w = 0.0, zeta = 0.0;
  if (ours) {
    kp = scalar_gain(values, "kp");
    kd = scalar_gain(values, "kd");
    w = std::sqrt(kp);
    zeta = kd / (2.0 * w);
    out["kp"] = kp;
    out["kd"] = kd;
    out["omega"] = w;
    out["zeta"] = zeta;
  }
  if (o.law == "pd_setpoint") {
    if (n != 1) throw std::invalid_argument("pd_setpoint's eq. 8 bound is for a 1-DOF arm");
    arm::model::Data d(robot.model);
    const double m = arm::model::mass_matrix(robot.model, d, Eigen::VectorXd::Zero(1))(0, 0);
    const auto b = arm::controller::best_pendulum_pd_bound(m, w, zeta, o.delta0, o.e0);
    valid = b.valid;
    reason = b.reason;
    env = arm::controller::theorem2_envelope(b.bounds, o.e0);
    out["cites"] = "Koditschek (1987), sec. 2.2.2, eqs. 6-8, Theorem 2";
    out["M"] = m;
    out["gamma0"] = b.gamma0;
    out["nu_P"] = b.nu_P;
    out["mu_P"] = b.mu_P;
    out["nu_Q"] = b.nu_Q;
    out["alpha"] = {b.bounds.alpha1, b.bounds.alpha2, b.bounds.alpha3, b.bounds.alpha4};
    text = fmt::format(
        "M = {:.6g} kg m^2, gamma0 = {:.4g}, nu_P = {:.4g}, mu_P = {:.4g}, nu_Q = {:.4g}\n", m,
        b.gamma0, b.nu_P, b.mu_P, b.nu_Q);
  } else if (o.law == "pd_tracking") {
    const auto ib = arm::model::sample_inertia_bounds(robot.model, o.samples, 1);
    const double mu_hat = arm::controller::sample_coriolis_bound(robot.model, o.samples, 2);
    const double delta0 = reference_speed_bound(o, n);
    const auto t4 = arm::controller::theorem4_envelope(
        {w, zeta, ib.smallest, ib.largest, mu_hat, o.domain, delta0}, o.e0);
    valid = t4.valid;
    reason = t4.reason;
    env = t4.envelope;
    out["cites"] = "Koditschek (1987), Proposition 5, eq. 26, Theorem 4";
    out["nu_M"] = ib.smallest;
    out["mu_M"] = ib.largest;
    out["mu_hat"] = mu_hat;
    out["delta0"] = delta0;
    out["gamma0"] = t4.gamma0;
    out["gamma0_min"] = t4.gamma0_min;
    out["alpha"] = {t4.bounds.alpha1, t4.bounds.alpha2, t4.bounds.alpha3, t4.bounds.alpha4};
    text = fmt::format(
        "nu_M = {:.4g}, mu_M = {:.4g} kg m^2, mu_hat = {:.4g} (sampled, {} configurations); "
        "delta0 = {:.4g} rad/s; gamma0 = {:.4g} (eq. 26: > {:.4g})\n",
        ib.smallest, ib.largest, mu_hat, o.samples, delta0, t4.gamma0, t4.gamma0_min);
  } else {
    own_certificate(*law, robot.model, o, out, env, valid, reason, text);
  }
  out["valid"] = valid;
  out["reason"] = reason;
  // null: the law gives no envelope at all (own_certificate), not one that failed
  if (!out.contains("envelope")) {
    out["envelope"] = {
        {"decay_rate", env.decay_rate}, {"chi", env.chi}, {"ultimate", env.ultimate}};
  }
  text += valid ? fmt::format("envelope |e(t)| <= exp(-{:.4g} t) {:.4g} + {:.4g}\n", env.decay_rate,
                              env.chi, env.ultimate)
                : fmt::format("no certificate: {}\n", reason);
  if (valid && o.simulate > 0.0) {
    const auto [worst, late] = simulate(robot, *law, o, env);
    out["simulation"] = {{"duration", o.simulate},
                         {"worst_ratio", worst},
                         {"late_error", late},
                         {"inside", worst <= 1.0}};
    text += fmt::format(
        "simulated {} s on the rigid plant: largest |e| / envelope = {:.4g} ({}); late |e| = "
        "{:.4g}, envelope limit / late |e| = {:.4g}\n",
        o.simulate, worst, worst <= 1.0 ? "inside" : "OUTSIDE", late, env.ultimate / late);
  }
  fmt::print("{}", o.json ? out.dump(2) + "\n" : text);
  return valid ? 0 : 1;
}

}  // namespace

int parse_and_run(int argc, char** argv) {
  CLI::App app{
      "Koditschek (1987)'s Lyapunov constants and envelope for a robot, a law and its gains."};
  Options o;
  app.add_option("robot", o.robot, "shipped robot name or robot .yaml file")->required();
  app.add_option("--robots-dir", o.dir, "extra directory to search for robot files");
  app.add_option("--law", o.law,
                 "pd_setpoint (1-DOF, eq. 8) or pd_tracking (Theorem 4); any other law (registry "
                 "name) is judged by its own envelope() and its Lyapunov function at the start")
      ->required();
  app.add_option("--gain", o.gains,
                 "name=value, repeatable; pd_setpoint and pd_tracking need kp=<w^2> and "
                 "kd=<2 zeta w>, scalars; other laws take their parameters (default: theirs)");
  arm::controller::add_plugin_option(app, o.plugins, "Its laws may be named by --law");
  app.add_option("--delta0", o.delta0,
                 "pd_setpoint: bound on the disturbance |d| [rad/s^2]; pd_tracking: bound on "
                 "|q_r'| [rad/s] (default: amplitude x rate x sqrt(n)); any other law: both")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--e0", o.e0, "[rad, rad/s stacked] |e(0)|")->check(CLI::NonNegativeNumber);
  app.add_option("--domain", o.domain, "pd_tracking: radius of the domain of eq. 26")
      ->check(CLI::PositiveNumber);
  app.add_option("--amplitude", o.amplitude, "[rad] reference sine amplitude (simulation)");
  app.add_option("--rate", o.rate, "[rad/s] reference sine rate (simulation)");
  app.add_option("--samples", o.samples, "configurations sampled for nu_M, mu_M, mu_hat")
      ->check(CLI::Range(1, 10000000));
  app.add_option("--simulate", o.simulate, "[s] also simulate this long and compare")
      ->check(CLI::NonNegativeNumber);
  app.add_flag("--json", o.json, "print JSON");
  if (const auto rc = arm::messages::parse_command_line(app, "arm-lyapunov", argc, argv))
    return *rc;
  const auto registry = arm::controller::load_plugin_option(o.plugins, "arm-lyapunov");
  if (!registry) return 2;
  try {
    return run(o, *registry);
  } catch (const std::exception& e) {
    fmt::print(stderr, "arm-lyapunov: error: {}\n", e.what());
    return 2;
  }
}

int main(int argc, char** argv) {
  try {
    return parse_and_run(argc, argv);
  } catch (...) {
    std::fputs("arm-lyapunov: internal error (please report it with the command line)\n", stderr);
  }
  return 2;
}
