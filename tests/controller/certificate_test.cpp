// The certificate's judgement (certificate.hpp) without a bus, and the laws' hypothesis checks
// it rests on: a certificate follows the robot model the plant announces, the checks cover the
// joint range (not q = 0), V is the theorem's V under an inertia-only error, a rest away from the
// set point is a violation, a reference held in steps has no certificate.
#include "arm/controller/certificate.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

#include "../model/test_support.hpp"
#include "arm/controller/registry.hpp"
#include "arm/model/dynamics.hpp"
#include "arm/model/parameters.hpp"
#include "closed_loop.hpp"

namespace arm::controller {
namespace {

using model::testing::load_shipped;
using testing::rigid_plant_options;

LyapunovReport certified_report() {
  LyapunovReport r;
  r.value = 1.0;
  r.certified = true;
  r.equation = "Theorem 3";
  return r;
}

// ---------------------------------------------------------------------------------------------
// RestDetector

// At rest only after `dwell` of |q'| below `speed`; moving restarts the clock; "away" beyond
// the tolerance. Times are exact multiples of 1 ms, the dwell comparison has 1e-9 s slack.
TEST(RestDetector, CountsARestOnlyAfterTheDwellAndResetsWhenTheArmMoves) {
  RestDetector d({1e-3, 0.5, 1e-2});
  const Eigen::VectorXd still = Eigen::Vector2d(5e-4, -5e-4);
  const Eigen::VectorXd moving = Eigen::Vector2d(2e-3, 0.0);
  const Eigen::VectorXd far = Eigen::Vector2d(0.3, 0.0), near = Eigen::Vector2d(5e-3, 0.0);
  EXPECT_FALSE(d.update(0.0, still, far).at_rest);
  EXPECT_FALSE(d.update(0.499, still, far).at_rest);
  const RestObservation r = d.update(0.5, still, far);
  EXPECT_TRUE(r.at_rest);
  EXPECT_TRUE(r.away);
  EXPECT_DOUBLE_EQ(r.error, 0.3);
  EXPECT_FALSE(d.update(0.6, moving, far).at_rest) << "moving restarts the clock";
  EXPECT_FALSE(d.update(1.0, still, far).at_rest);
  EXPECT_TRUE(d.update(1.5, still, far).at_rest);
  const RestObservation n = d.update(1.6, still, near);
  EXPECT_TRUE(n.at_rest);
  EXPECT_FALSE(n.away) << "5e-3 rad is within the 1e-2 rad tolerance";
  d.reset();
  EXPECT_FALSE(d.update(1.7, still, far).at_rest);
}

// ---------------------------------------------------------------------------------------------
// judge_certificate

TEST(JudgeCertificate, ARestAwayFromTheSetPointContradictsASetPointCertificate) {
  CertificateInputs in;
  in.report = certified_report();
  in.set_point_law = true;
  in.rest = {true, 0.8, 0.47, true};
  const CertificateJudgement j = judge_certificate(in);
  EXPECT_EQ(j.status, CertificateStatus::kViolated);
  EXPECT_NE(j.reason.find("at rest away from its set point"), std::string::npos) << j.reason;
  EXPECT_NE(j.reason.find("0.47 rad"), std::string::npos) << j.reason;
  // At rest at the set point: certified. Not a set-point law (a moving reference, an objective):
  // the rest says nothing about it.
  in.rest = {true, 0.8, 1e-4, false};
  EXPECT_EQ(judge_certificate(in).status, CertificateStatus::kCertified);
  in.rest = {true, 0.8, 0.47, true};
  in.set_point_law = false;
  EXPECT_EQ(judge_certificate(in).status, CertificateStatus::kCertified);
  // A law that claims nothing is not contradicted: no certificate, with its own reason.
  in.set_point_law = true;
  in.report.certified = false;
  in.report.reason = "the controller's model differs from the robot's";
  const CertificateJudgement u = judge_certificate(in);
  EXPECT_EQ(u.status, CertificateStatus::kNoCertificate);
  EXPECT_EQ(u.reason, in.report.reason);
}

TEST(JudgeCertificate, AReferenceHeldInStepsHasNoCertificateEvenWithAnEnvelope) {
  CertificateInputs in;
  in.report = certified_report();
  in.envelope = CertificateEnvelope{true, "", "Theorem 4", 1.0, 1.0, 0.0};
  in.error_norm = 0.1;
  in.stepped_reference = true;
  const CertificateJudgement j = judge_certificate(in);
  EXPECT_EQ(j.status, CertificateStatus::kNoCertificate);
  EXPECT_NE(j.reason.find("held in steps"), std::string::npos) << j.reason;
  EXPECT_NE(j.reason.find("Theorem 4 does not apply"), std::string::npos) << j.reason;
  in.stepped_reference = false;
  EXPECT_EQ(judge_certificate(in).status, CertificateStatus::kCertified);
}

TEST(JudgeCertificate, PlantFlagsMonitorAndEnvelopeDecideInOrder) {
  CertificateInputs in;
  in.report = certified_report();
  in.plant.joints.resize(2);
  in.plant.joints[1].torque_saturated = true;
  in.verdict.violated = true;
  in.verdict.reason = "V' exceeded";
  CertificateJudgement j = judge_certificate(in);
  EXPECT_EQ(j.status, CertificateStatus::kNoCertificate);
  EXPECT_NE(j.reason.find("joint 1 saturated (torque)"), std::string::npos) << j.reason;
  in.plant.joints[1].torque_saturated = false;
  in.plant.watchdog_fallback = true;
  EXPECT_NE(judge_certificate(in).reason.find("watchdog"), std::string::npos);
  in.plant.watchdog_fallback = false;
  j = judge_certificate(in);
  EXPECT_EQ(j.status, CertificateStatus::kViolated);
  EXPECT_EQ(j.reason, "V' exceeded");
  in.verdict = {};
  in.envelope = CertificateEnvelope{true, "", "Theorem 4", 1.0, 0.5, 0.01};
  in.envelope_time = 0.0;
  in.error_norm = 0.6;  // outside 0.5 + 0.01
  j = judge_certificate(in);
  EXPECT_EQ(j.status, CertificateStatus::kViolated);
  EXPECT_NE(j.reason.find("outside the envelope"), std::string::npos) << j.reason;
  EXPECT_NE(j.equation.find("envelope: Theorem 4"), std::string::npos) << j.equation;
  in.error_norm = 0.4;
  EXPECT_EQ(judge_certificate(in).status, CertificateStatus::kCertified);
}

// ---------------------------------------------------------------------------------------------
// The laws' hypotheses follow the robot model

ControlContext exact_context(const model::Model& m) {
  ControlContext c;
  c.model = m;
  c.robot_model = m;
  c.dt = 1e-3;
  return c;
}

// A payload's case, in-process: computed torque holds the 2-link at rest at q = (0.3, 0.5) rad
// (the adaptive_payload_2link scenario's posture); at t = 2 s a 1 kg payload 0.26 m along the last
// body (the scenario's). The arm sags (measured 0.63 rad at most, asserted > 0.1 rad:
// a payload of 1 kg on links of about 1 kg cannot be held by a law that does not know it) and the
// law, told of the new robot model as the node does on PLANT_PAYLOAD, reports no certificate from
// then on, naming the model difference; the node's judgement (with a rest detector and the
// monitor) never says certified after the payload. Before it, every report is certified.
TEST(CertificateFollowsTheRobot, APayloadVoidsComputedTorquesCertificateUntilTheEnd) {
  const model::RobotDescription robot = load_shipped("planar_2link");
  const auto law = default_registry().create("computed_torque");
  ASSERT_TRUE(law->configure(exact_context(robot.model), {}).ok);
  plant::Plant plant(robot, rigid_plant_options());
  const Eigen::VectorXd q0 = Eigen::Vector2d(0.3, 0.5);
  plant.set_state(q0, Eigen::VectorXd::Zero(2));
  const Reference ref{q0, {}, {}, std::nullopt, nullptr};
  LyapunovMonitor monitor;
  RestDetector rest;
  bool payload = false;
  int certified_after = 0, reports_after = 0, certified_before = 0, reports_before = 0;
  double sag = 0.0;
  for (int k = 0; k <= 6000; ++k) {
    const double t = k * 1e-3;
    if (k == 2000) {
      plant.set_payload(1.0, Eigen::Vector3d(0.0, 0.0, -0.26));
      law->update_robot_model(plant.model());  // what the node does on PLANT_PAYLOAD
      monitor.reset();
      rest.reset();
      payload = true;
    }
    const plant::Measurement& y = plant.measurement();
    const JointState s{t, y.q, y.qd};
    if (k == 0) law->activate(s, ref);
    const Eigen::VectorXd tau = law->compute(s, ref);
    CertificateInputs in;
    in.report = law->lyapunov(s, ref);
    in.verdict = monitor.update(
        {t, in.report.value, in.report.derivative, in.report.certified, in.report.half_step_rate});
    in.set_point_law = true;
    in.rest = rest.update(t, y.qd, y.q - q0);
    const CertificateJudgement j = judge_certificate(in);
    if (payload) {
      ++reports_after;
      certified_after += j.status == CertificateStatus::kCertified ? 1 : 0;
      if (k == 2001) {
        EXPECT_NE(j.reason.find("differs from the robot's"), std::string::npos) << j.reason;
      }
      sag = std::max(sag, (y.q - q0).norm());
    } else {
      ++reports_before;
      certified_before += j.status == CertificateStatus::kCertified ? 1 : 0;
    }
    plant.step({plant::InputMode::kTorque, tau});
  }
  std::cout << "payload sag " << sag << " rad; certified " << certified_before << "/"
            << reports_before << " before, " << certified_after << "/" << reports_after
            << " after\n";
  EXPECT_GT(sag, 0.1);
  EXPECT_EQ(certified_before, reports_before);
  EXPECT_EQ(certified_after, 0);
}

// A law with the exact model is certified; told of a payload it is not; told the payload is gone
// (mass 0: the robot file's model again) it is certified again. Its commands never change.
TEST(CertificateFollowsTheRobot, EveryModelBasedLawFollowsUpdateRobotModel) {
  const model::RobotDescription robot = load_shipped("planar_2link");
  const model::Model heavy = model::with_point_mass(robot.model, 1, 1.0, Eigen::Vector3d::Zero());
  const JointState s{0.0, Eigen::Vector2d(0.3, -0.2), Eigen::Vector2d(0.1, 0.0)};
  const Reference ref{Eigen::Vector2d(0.5, 0.1), {}, {}, std::nullopt, nullptr};
  for (const char* name : {"pd_gravity", "pd_tracking", "computed_torque", "inverse_dynamics_pd"}) {
    SCOPED_TRACE(name);
    const auto law = default_registry().create(name);
    ASSERT_TRUE(law->configure(exact_context(robot.model), {}).ok);
    law->activate(s, ref);
    const Eigen::VectorXd tau = law->compute(s, ref);
    if (std::string(name) != "inverse_dynamics_pd") {  // not LTI: never certified on the 2-link
      EXPECT_TRUE(law->lyapunov(s, ref).certified) << law->lyapunov(s, ref).reason;
    }
    ASSERT_TRUE(law->update_robot_model(heavy).ok);
    const LyapunovReport r = law->lyapunov(s, ref);
    EXPECT_FALSE(r.certified);
    EXPECT_FALSE(r.reason.empty());
    EXPECT_EQ(law->compute(s, ref), tau) << "the commands do not change";
    if (std::string(name) != "inverse_dynamics_pd") {
      ASSERT_TRUE(law->update_robot_model(robot.model).ok);
      EXPECT_TRUE(law->lyapunov(s, ref).certified) << law->lyapunov(s, ref).reason;
    }
  }
  // Slotine-Li's theorem covers any unknown parameters (the error p-hat - p is part of its V):
  // still certified after the payload, and its V now holds the payload's parameter error.
  const auto adaptive = default_registry().create("slotine_li");
  ASSERT_TRUE(adaptive->configure(exact_context(robot.model), {}).ok);
  adaptive->activate(s, ref);
  const double v_before = adaptive->lyapunov(s, ref).value;
  ASSERT_TRUE(adaptive->update_robot_model(heavy).ok);
  const LyapunovReport a = adaptive->lyapunov(s, ref);
  EXPECT_TRUE(a.certified) << a.reason;
  EXPECT_GT(a.value, v_before);
  const auto law = default_registry().create("pd_gravity");
  EXPECT_FALSE(law->update_robot_model(heavy).ok) << "before configure";
  ASSERT_TRUE(law->configure(exact_context(robot.model), {}).ok);
  EXPECT_FALSE(law->update_robot_model(load_shipped("pendulum_1dof").model).ok) << "1 joint";
}

// The hypothesis k-hat = k is checked over the joint range: a second link 50 % heavier agrees
// with the robot at q = 0 (the 2-link hangs straight down, k(0) = 0 for any masses), so a check
// at q = 0 or at the state certifies it there; the sampled check does not, at any state.
TEST(HypothesesCoverTheJointRange, AMassErrorInvisibleAtQZeroVoidsTheCertificate) {
  const model::RobotDescription robot = load_shipped("planar_2link");
  Eigen::VectorXd p = model::parameters(robot.model);
  p.segment(model::kParametersPerBody, 4) *= 1.5;  // link 2: m and m c
  ControlContext c = exact_context(model::with_parameters(robot.model, p));
  c.robot_model = robot.model;
  {
    model::Data d(c.model), rd(robot.model);
    ASSERT_LT((model::gravity(c.model, d, Eigen::Vector2d::Zero()) -
               model::gravity(robot.model, rd, Eigen::Vector2d::Zero()))
                  .norm(),
              1e-12)
        << "the premise: k-hat(0) = k(0)";
  }
  const JointState s{0.0, Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero()};
  const Reference ref{Eigen::Vector2d::Zero(), {}, {}, std::nullopt, nullptr};
  for (const char* name : {"pd_gravity", "pd_tracking", "computed_torque", "pole_placement"}) {
    SCOPED_TRACE(name);
    const auto law = default_registry().create(name);
    if (!law->configure(c, {}).ok) continue;  // pole_placement: LTI arms only
    law->activate(s, ref);
    const LyapunovReport r = law->lyapunov(s, ref);
    EXPECT_FALSE(r.certified);
    EXPECT_NE(r.reason.find("sampled configurations"), std::string::npos) << r.reason;
  }
  const auto tracking = default_registry().create("pd_tracking");
  ASSERT_TRUE(tracking->configure(c, {}).ok);
  const auto env = tracking->envelope({0.1, 0.5, 0.0, 1.0});
  ASSERT_TRUE(env.has_value());
  EXPECT_FALSE(env->valid) << "Theorem 4's error system needs k-hat = k everywhere";
}

// An inertia-only error (rotational inertias x 1.5, masses and centres of mass exact, so
// k-hat = k): Theorem 3 still holds and pd_gravity stays certified, on the theorem's V, the arm's
// energy with the robot's M, not M-hat's. Checked against V computed here with the robot's M
// (to 1e-12 relative: the same arithmetic), and V never rises along the closed loop on the true
// arm (1e-9 of V(0): rounding; the rise measured with M-hat's V is of order 1e-3 V(0)).
TEST(TheReportedVIsTheTheoremsV, InertiaOnlyErrorKeepsTheCertificateOnTheRobotsEnergy) {
  const model::RobotDescription robot = load_shipped("planar_2link");
  Eigen::VectorXd p = model::parameters(robot.model);
  for (int b = 0; b < 2; ++b) p.segment(b * model::kParametersPerBody + 4, 6) *= 1.5;
  ControlContext c = exact_context(model::with_parameters(robot.model, p));
  c.robot_model = robot.model;
  const auto law = default_registry().create("pd_gravity");
  ASSERT_TRUE(law->configure(c, {{"kp", {20.0, 10.0}}, {"kd", {3.0, 0.5}}}).ok);
  plant::Plant plant(robot, rigid_plant_options());
  plant.set_state(Eigen::Vector2d(0.3, -0.4), Eigen::Vector2d(0.5, 0.5));
  const Eigen::VectorXd target = Eigen::Vector2d(0.8, 0.2);
  const testing::Trace trace =
      testing::run_closed_loop(plant, *law, testing::set_point(target), 3.0);
  model::Data rd(robot.model);
  for (std::size_t k = 0; k < trace.t.size(); k += 100) {
    const LyapunovReport& r = trace.lyapunov[k];
    ASSERT_TRUE(r.certified) << r.reason;
    const Eigen::VectorXd e = trace.q[k] - target;
    const Eigen::Vector2d k1(20.0, 10.0);
    const double v =
        0.5 * e.dot(k1.cwiseProduct(e)) +
        0.5 * trace.qd[k].dot(model::mass_matrix(robot.model, rd, trace.q[k]) * trace.qd[k]);
    ASSERT_NEAR(r.value, v, 1e-12 * std::max(1.0, v)) << "t = " << trace.t[k];
  }
  EXPECT_NE(trace.lyapunov.front().equation.find("M of the robot model"), std::string::npos)
      << trace.lyapunov.front().equation;
  EXPECT_LE(trace.max_rise_of_v(), 1e-9 * trace.lyapunov.front().value);
}

}  // namespace
}  // namespace arm::controller
