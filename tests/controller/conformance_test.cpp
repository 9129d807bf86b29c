// One conformance suite over every registered control law (after OMPL's planner conformance
// tests): construct, defaults valid, refusals that name the parameter, bumpless activation, a
// short closed loop on the plant library, V finite and, when certified, never increasing.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <map>
#include <string>

#include "../model/test_support.hpp"
#include "arm/controller/certificate.hpp"
#include "arm/controller/lyapunov_monitor.hpp"
#include "arm/controller/registry.hpp"
#include "arm/model/dynamics.hpp"
#include "closed_loop.hpp"
#include "objective_fixtures.hpp"

namespace arm::controller {
namespace {

using model::testing::load_shipped;
using testing::rigid_plant_options;
using testing::run_closed_loop;
using testing::set_point;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

ControlContext context_for(const model::RobotDescription& robot) {
  ControlContext c;
  c.model = robot.model;
  c.robot_model = robot.model;
  c.dt = rigid_plant_options().dt;
  return c;
}

// The robot a law runs on in this suite: the 2-link arm in a vertical plane (gravity, coupled
// M(q)) if the law accepts it, else Koditschek (1987)'s horizontal pendulum (LTI-only laws).
struct Accepted {
  model::RobotDescription robot;
  ControlContext context;
};
Accepted accepting_robot(ControlLaw& law) {
  for (const char* name : {"planar_2link", "pendulum_1dof"}) {
    model::RobotDescription robot = load_shipped(name);
    ControlContext c = context_for(robot);
    if (law.configure(c, {}).ok) return {robot, c};
  }
  ADD_FAILURE() << law.name() << " runs on no shipped robot with its defaults";
  return {};
}

class EveryLaw : public ::testing::TestWithParam<std::string> {
 protected:
  std::unique_ptr<ControlLaw> make() const { return default_registry().create(GetParam()); }
};

TEST_P(EveryLaw, ConstructsAndDescribesItself) {
  const auto law = make();
  ASSERT_NE(law, nullptr);
  EXPECT_EQ(law->name(), GetParam());
  EXPECT_FALSE(law->description().empty());
  EXPECT_FALSE(law->equation().empty());
  EXPECT_FALSE(law->configured());
  EXPECT_FALSE(law->parameter_specs().empty());
  for (const ParameterSpec& s : law->parameter_specs()) {
    EXPECT_FALSE(s.name.empty());
    EXPECT_FALSE(s.unit.empty()) << s.name;
    EXPECT_FALSE(s.description.empty()) << s.name;
    EXPECT_TRUE(s.lower_exclusive ? s.default_value > s.lower : s.default_value >= s.lower)
        << s.name;
    EXPECT_LE(s.default_value, s.upper) << s.name;
  }
  // Lifecycle order is enforced.
  const JointState x{0.0, Eigen::VectorXd::Zero(1), Eigen::VectorXd::Zero(1)};
  EXPECT_THROW(law->compute(x, {Eigen::VectorXd::Zero(1), {}, {}, {}, {}}), ControlError);
}

TEST_P(EveryLaw, DefaultsAreValidAndARefusedRobotIsNamed) {
  const auto law = make();
  for (const char* name : {"pendulum_1dof", "planar_2link", "puma560", "panda"}) {
    const model::RobotDescription robot = load_shipped(name);
    const ConfigureResult r = law->configure(context_for(robot), {});
    if (!r.ok) {
      // The only refusal with defaults is "this robot cannot run the law", naming the robot.
      EXPECT_NE(r.reason.find(name), std::string::npos) << r.reason;
    }
  }
  (void)accepting_robot(*law);
}

TEST_P(EveryLaw, RefusesBadParametersNamingThem) {
  const auto law = make();
  const Accepted a = accepting_robot(*law);
  const int n = a.context.model.dof();
  ASSERT_TRUE(law->configured());
  const auto expect_refused = [&](const ParameterValues& v, const std::string& name,
                                  const char* what) {
    const ConfigureResult r = law->configure(a.context, v);
    EXPECT_FALSE(r.ok) << what << " of '" << name << "' accepted";
    EXPECT_NE(r.reason.find("'" + name + "'"), std::string::npos) << what << ": " << r.reason;
    EXPECT_TRUE(law->configured()) << "a refusal must leave the law configured as it was";
  };
  expect_refused({{"no_such_gain", {1.0}}}, "no_such_gain", "unknown name");
  for (const ParameterSpec& s : law->parameter_specs()) {
    expect_refused({{s.name, {kNaN}}}, s.name, "NaN");
    expect_refused({{s.name, {std::numeric_limits<double>::infinity()}}}, s.name, "Inf");
    expect_refused({{s.name, {}}}, s.name, "no value");
    if (std::isfinite(s.lower)) {
      expect_refused({{s.name, {s.lower_exclusive ? s.lower : s.lower - 1.0}}}, s.name, "below");
    }
    if (std::isfinite(s.upper)) expect_refused({{s.name, {2.0 * s.upper + 1.0}}}, s.name, "above");
    if (s.shape != ParameterShape::kScalar) {
      expect_refused(
          {{s.name, std::vector<double>(static_cast<std::size_t>(n + 1), s.default_value)}}, s.name,
          "wrong size");
    } else {
      expect_refused({{s.name, {s.default_value, s.default_value}}}, s.name, "two values");
    }
    if (s.shape == ParameterShape::kMatrix && n >= 2) {
      // Symmetric, eigenvalues d - 2d and d + 2d: indefinite.
      std::vector<double> m(static_cast<std::size_t>(n * n), 0.0);
      for (int i = 0; i < n; ++i) m[static_cast<std::size_t>(i * n + i)] = s.default_value;
      m[1] = m[static_cast<std::size_t>(n)] = 2.0 * s.default_value;
      expect_refused({{s.name, m}}, s.name, "indefinite matrix");
      m[static_cast<std::size_t>(n)] = 0.0;
      expect_refused({{s.name, m}}, s.name, "asymmetric matrix");
    }
    if (s.shape == ParameterShape::kPerJoint) {
      std::vector<double> v(static_cast<std::size_t>(n), s.default_value);
      v.back() = kNaN;
      const ConfigureResult r = law->configure(a.context, {{s.name, v}});
      EXPECT_FALSE(r.ok);
      EXPECT_NE(r.reason.find(s.name + "'[" + std::to_string(n - 1) + "]"), std::string::npos)
          << r.reason;
    }
  }
  // "name[j]" sets one joint of a per-joint parameter; a bad index is refused naming the key.
  for (const ParameterSpec& s : law->parameter_specs()) {
    if (s.shape != ParameterShape::kPerJoint) continue;
    const std::string key = s.name + "[" + std::to_string(n - 1) + "]";
    ASSERT_TRUE(law->configure(a.context, {{key, {s.default_value}}}).ok) << key;
    EXPECT_EQ(law->parameters().vector(s.name)[n - 1], s.default_value);
    expect_refused({{s.name + "[" + std::to_string(n) + "]", {s.default_value}}}, s.name,
                   "joint index out of range");
    expect_refused({{key, {kNaN}}}, s.name, "NaN in one joint");
  }
  // Wrong-sized states are refused by compute, naming the field.
  law->activate({0.0, Eigen::VectorXd::Zero(n), Eigen::VectorXd::Zero(n)},
                {Eigen::VectorXd::Zero(n), {}, {}, {}, {}});
  try {
    (void)law->compute({0.0, Eigen::VectorXd::Zero(n + 1), Eigen::VectorXd::Zero(n)},
                       {Eigen::VectorXd::Zero(n), {}, {}, {}, {}});
    ADD_FAILURE() << "wrong-sized q accepted";
  } catch (const ControlError& e) {
    EXPECT_NE(std::string(e.what()).find("state.q"), std::string::npos) << e.what();
  }
}

// A law taking over a moving arm must not add a jump of its own: its first command equals the
// command of the same law had it been running all along (memoryless laws, to rounding,
// 1e-12 relative), i.e. the jump from the previous law is only what the new law's gains and
// model imply at that state. A law with memory (the open-loop impulse) restarts its plan from
// the state: its first command is the start impulse M-hat (v - q0') / dt, checked in
// paper_claims_test (OpenLoop...); here it must be finite and the same on re-activation.
TEST_P(EveryLaw, ActivatesWithoutAJumpOfItsOwn) {
  const auto running = make();
  const Accepted a = accepting_robot(*running);
  const int n = a.context.model.dof();
  plant::Plant plant(a.robot, rigid_plant_options());
  plant.set_state(Eigen::VectorXd::Constant(n, 0.3), Eigen::VectorXd::Constant(n, 0.8));
  const auto reference = set_point(Eigen::VectorXd::Constant(n, 0.6));
  (void)run_closed_loop(plant, *running, reference, 0.2);
  const plant::Measurement& y = plant.measurement();
  const JointState now{0.2, y.q, y.qd};
  ASSERT_GT(y.qd.norm(), 1e-3) << "the arm should be moving";

  const auto fresh = make();
  ASSERT_TRUE(fresh->configure(a.context, {}).ok);
  fresh->activate(now, reference(0.2));
  const Eigen::VectorXd first = fresh->compute(now, reference(0.2));
  ASSERT_TRUE(first.allFinite());
  if (!fresh->has_memory()) {
    const Eigen::VectorXd continued = running->compute(now, reference(0.2));
    EXPECT_LE((first - continued).norm(), 1e-12 * std::max(1.0, continued.norm()))
        << "first " << first.transpose() << " vs running " << continued.transpose();
  } else {
    fresh->activate(now, reference(0.2));
    EXPECT_EQ(fresh->compute(now, reference(0.2)), first);
  }
}

// A short closed loop on the rigid-body plant (motors, friction, saturation and hard stops off:
// see rigid_plant_options) towards a set point from a moving start.
//  - every law: V finite at every sample; the arm settles (|q'| < 1e-2 rad/s over the last
//    second: well above the plant's rounding, well below the 0.5 rad/s start);
//  - a certified law: its error falls below 1 % of the initial error within 6 s; V never rises
//    above a value it reached by more than 1e-6 V(0); and its predicted V' integrates to the
//    change of V: |sum V'_k dt - (V_N - V_0)| <= 1e-2 V(0).
//    Why these tolerances: the plant steps semi-implicitly at dt = 1 ms (symplectic Euler),
//    whose energy error on an oscillator of natural frequency w is bounded by ~ w dt / 2 of the
//    oscillating energy and does not accumulate; with damping, V falls by 2 zeta w dt of the
//    kinetic part each step, which dominates that error except near the turning points where the
//    error term vanishes too. Measured rises are 0 (every certified law here, V(k+1) <= V(k));
//    1e-6 V(0) is the margin for rounding. The V' sum is a rectangle rule: its error is
//    O(dt) of the total change (measured below 1e-3 V(0)); 1e-2 leaves a factor of ten.
// Each law's certificate on this standard run, as the node would publish it (judge_certificate
// with the LyapunovMonitor and a RestDetector at their defaults): certified on every report from
// `from` on (before it: no certificate; every law here is certified from the start or never,
// the gradient law too, since it activates with its objective and does not blend), or never
// certified, with a phrase of the reason. A law whose status changes, or a new law
// without an entry, fails here.
struct ExpectedCertificate {
  CertificateStatus status;
  double from;          // [s]
  const char* because;  // a phrase of the reason (no certificate)
};
const std::map<std::string, ExpectedCertificate>& expected_certificates() {
  static const std::map<std::string, ExpectedCertificate> table = {
      {"open_loop_impulse", {CertificateStatus::kNoCertificate, 0.0, "open loop"}},
      {"pd_setpoint", {CertificateStatus::kNoCertificate, 0.0, "gravity"}},
      {"pd_gravity", {CertificateStatus::kCertified, 0.0, ""}},
      {"pole_placement", {CertificateStatus::kCertified, 0.0, ""}},
      {"computed_torque", {CertificateStatus::kCertified, 0.0, ""}},
      {"inverse_dynamics_pd", {CertificateStatus::kNoCertificate, 0.0, "no global certificate"}},
      {"pd_tracking", {CertificateStatus::kCertified, 0.0, ""}},
      {"inertia_square_root", {CertificateStatus::kCertified, 0.0, ""}},
      {"resolved_acceleration", {CertificateStatus::kNoCertificate, 0.0, "not a diffeomorphism"}},
      {"gradient", {CertificateStatus::kCertified, 0.0, ""}},
      {"mrac_1dof", {CertificateStatus::kCertified, 0.0, ""}},
      {"adaptive_gravity_pd", {CertificateStatus::kNoCertificate, 0.0, "manifold"}},
      {"adaptive_computed_torque",
       {CertificateStatus::kNoCertificate, 0.0, "no convergence proof"}},
      {"craig_hsu_sastry", {CertificateStatus::kCertified, 0.0, ""}},
      {"slotine_li", {CertificateStatus::kCertified, 0.0, ""}},
      {"tomei_adaptive_pd", {CertificateStatus::kCertified, 0.0, ""}},
  };
  return table;
}

const char* status_name(CertificateStatus s) {
  switch (s) {
    case CertificateStatus::kCertified:
      return "certified";
    case CertificateStatus::kViolated:
      return "violated";
    case CertificateStatus::kNoCertificate:
      break;
  }
  return "no certificate";
}

TEST_P(EveryLaw, ClosedLoopSettlesWithItsExpectedCertificate) {
  const auto law = make();
  const auto expected_it = expected_certificates().find(law->name());
  ASSERT_NE(expected_it, expected_certificates().end())
      << law->name() << " has no entry in expected_certificates()";
  const ExpectedCertificate& expected = expected_it->second;
  const Accepted a = accepting_robot(*law);
  const int n = a.context.model.dof();
  plant::Plant plant(a.robot, rigid_plant_options());
  Eigen::VectorXd q0 = Eigen::VectorXd::LinSpaced(n, 0.3, -0.4);
  plant.set_state(q0, Eigen::VectorXd::Constant(n, 0.5));
  const Eigen::VectorXd target = Eigen::VectorXd::LinSpaced(n, 0.8, 0.2);
  // The task-encoding laws follow an objective: eq. 19 in joint space towards the same target,
  // eps = 5 |q - target|^2 (a joint stiffness of 10 N m/rad); the other laws ignore it.
  planner::Objective joint_goal;
  joint_goal.id = 1;
  joint_goal.goal_kind = planner::GoalKind::kJoint;
  joint_goal.q_goal = target;
  joint_goal.tool = planner::tool_point(a.robot.model, "", Eigen::Vector3d::Zero());
  joint_goal.terms.push_back(
      {planner::TermKind::kEndpointQuadratic, planner::Space::kJoint, "goal", 5.0, {}});
  const testing::Trace trace = run_closed_loop(
      plant, *law,
      testing::with_objective(target, std::make_shared<const planner::Objective>(joint_goal)), 6.0);
  for (const auto& r : trace.lyapunov) {
    ASSERT_TRUE(std::isfinite(r.value)) << r.equation;
    ASSERT_FALSE(r.equation.empty());
    if (!r.certified) {
      ASSERT_FALSE(r.reason.empty());
    }
  }
  EXPECT_LT(trace.max_speed_after(5.0), 1e-2);
  const double e0 = (q0 - target).cwiseAbs().maxCoeff();
  RecordProperty("robot", a.robot.model.name);
  RecordProperty("final_error", std::to_string(trace.max_error_after(5.9)));
  // The node's judgement on every report (the on-line check at default tolerances raises no
  // violation on a nominal run; a rest away from the target would).
  LyapunovMonitor monitor;
  RestDetector rest;
  long checked = 0;
  std::size_t first = trace.t.size();
  for (std::size_t k = 0; k < trace.t.size(); ++k) {
    const auto& r = trace.lyapunov[k];
    CertificateInputs in;
    in.report = r;
    in.verdict = monitor.update({trace.t[k], r.value, r.derivative, r.certified, r.half_step_rate});
    checked += in.verdict.checked ? 1 : 0;
    in.set_point_law = law->objective_evaluation() == nullptr;
    in.rest = rest.update(trace.t[k], trace.qd[k], trace.error[k]);
    const CertificateJudgement j = judge_certificate(in);
    ASSERT_NE(j.status, CertificateStatus::kViolated) << law->name() << ": " << j.reason;
    const bool in_force = trace.t[k] >= expected.from - 1e-9;
    if (in_force && first == trace.t.size()) first = k;
    const CertificateStatus want = in_force ? expected.status : CertificateStatus::kNoCertificate;
    ASSERT_EQ(status_name(j.status), std::string(status_name(want)))
        << law->name() << " at t = " << trace.t[k] << ": " << j.reason;
    if (in_force && expected.status == CertificateStatus::kNoCertificate) {
      ASSERT_NE(j.reason.find(expected.because), std::string::npos) << j.reason;
    }
  }
  if (expected.status != CertificateStatus::kCertified) {
    std::cout << law->name() << " on " << a.robot.model.name << ": not certified ("
              << trace.lyapunov.back().reason << "), final error " << trace.max_error_after(5.9)
              << " rad\n";
    return;
  }
  // The certified laws' strongest checks, from `from` on.
  EXPECT_GT(checked, 500) << "intervals tested before V reached its floor";
  EXPECT_LT(trace.max_error_after(5.9), 1e-2 * e0);
  const double v0 = trace.lyapunov[first].value;
  double lowest = v0, rise = 0.0, integral = 0.0;
  bool has_derivative = true;
  for (std::size_t k = first; k < trace.t.size(); ++k) {
    lowest = std::min(lowest, trace.lyapunov[k].value);
    rise = std::max(rise, trace.lyapunov[k].value - lowest);
    if (k + 1 < trace.t.size()) {
      has_derivative = has_derivative && trace.lyapunov[k].derivative.has_value();
      if (has_derivative) integral += *trace.lyapunov[k].derivative * (trace.t[k + 1] - trace.t[k]);
    }
  }
  RecordProperty("max_rise_of_v_over_v0", std::to_string(rise / v0));
  EXPECT_LE(rise, 1e-6 * v0) << "V rose by " << rise << " (V0 = " << v0 << ")";
  if (has_derivative) {
    const double change = trace.lyapunov.back().value - v0;
    std::cout << law->name() << ": V0 = " << v0 << ", change " << change << ", integral of V' "
              << integral << "\n";
    EXPECT_NEAR(integral, change, 1e-2 * v0);
  }
}

struct LawName {
  std::string operator()(const ::testing::TestParamInfo<std::string>& p) const { return p.param; }
};
INSTANTIATE_TEST_SUITE_P(Registry, EveryLaw, ::testing::ValuesIn(default_registry().names()),
                         LawName());

TEST(Registry, UnknownLawIsRefusedNamingTheKnownOnes) {
  try {
    (void)default_registry().create("r2d2");
    FAIL();
  } catch (const ControlError& e) {
    EXPECT_NE(std::string(e.what()).find("pd_gravity"), std::string::npos) << e.what();
  }
  EXPECT_GE(default_registry().names().size(), 7U);
}

}  // namespace
}  // namespace arm::controller
