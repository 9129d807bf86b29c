// The pure parts of PARAMETER_ESTIMATE (controller/node/parameter_estimate_wire.hpp): the
// message's round trip through lcm-gen's encode/decode and its field checks, the error norm
// against another robot's truth, the controller's model error and the truth with a payload.
#include "parameter_estimate_wire.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <vector>

#include "arm/messages/decode.hpp"
#include "arm/model/loaders.hpp"
#include "arm/model/parameters.hpp"
#include "arm_msgs/parameter_estimate_t.hpp"

namespace arm::controller {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

model::Model two_link() {
  return model::load_robot("planar_2link", {std::filesystem::path(ARM_SHARE_DIR) / "robots"}).model;
}

ParameterEstimate three_entries() {
  ParameterEstimate e;
  e.names = {"link2.m", "link2.m_cx", "alpha"};
  e.units = {"kg", "kg m", "N m/rad"};
  e.estimate = Eigen::Vector3d(2.0, 0.1, 5.0);
  e.adapted = {true, true, false};
  e.interventions = 3;
  return e;
}

// Error norm over the adapted entries only: |(2 - 1.5, 0.1 - 0.3)| = sqrt(0.29); entry 3 (not
// adapted, off by 4) must not count. Exact arithmetic on these numbers: tolerance 1e-15.
TEST(ParameterEstimateWire, ErrorNormAgainstATruthCountsOnlyAdaptedEntries) {
  const ParameterEstimate e =
      estimate_against(three_entries(), Eigen::VectorXd(Eigen::Vector3d(1.5, 0.3, 1.0)));
  ASSERT_TRUE(e.truth && e.error_norm);
  EXPECT_NEAR(*e.error_norm, std::sqrt(0.29), 1e-15);
  const ParameterEstimate none = estimate_against(three_entries(), std::nullopt);
  EXPECT_FALSE(none.truth || none.error_norm);
  const ParameterEstimate wrong = estimate_against(three_entries(), Eigen::VectorXd::Zero(2));
  EXPECT_FALSE(wrong.truth || wrong.error_norm);  // a truth of another shape is no truth
}

// Every field survives encode -> bytes -> decode bit for bit (doubles are copied, not
// converted); a message without truth carries NaN with both flags off and passes the checks.
TEST(ParameterEstimateWire, RoundTripKeepsEveryFieldAndPassesTheFieldChecks) {
  const ParameterEstimate e =
      estimate_against(three_entries(), Eigen::VectorXd(Eigen::Vector3d(1.5, 0.3, 1.0)));
  arm_msgs::parameter_estimate_t m;
  fill_parameter_estimate(m, 123, 77, 4, "slotine_li", 99, 4242, e, 1.0);
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(m.getEncodedSize()));
  ASSERT_EQ(m.encode(bytes.data(), 0, static_cast<int>(bytes.size())),
            static_cast<int>(bytes.size()));
  std::string why;
  const auto back = messages::decode<arm_msgs::parameter_estimate_t>(
      bytes.data(), static_cast<int>(bytes.size()), &why);
  ASSERT_TRUE(back) << why;
  EXPECT_EQ(back->utime, 123);
  EXPECT_EQ(back->sender_id, 77);
  EXPECT_EQ(back->seq, 4);
  EXPECT_EQ(back->law_name, "slotine_li");
  EXPECT_EQ(back->state_seq, 99);
  EXPECT_EQ(back->state_sender_id, 4242);
  EXPECT_EQ(back->num_entries, 3);
  EXPECT_EQ(back->names, e.names);
  EXPECT_EQ(back->units, e.units);
  EXPECT_EQ(back->estimate, (std::vector<double>{2.0, 0.1, 5.0}));
  EXPECT_EQ(back->truth, (std::vector<double>{1.5, 0.3, 1.0}));
  EXPECT_EQ(back->adapted, (std::vector<std::int8_t>{1, 1, 0}));
  EXPECT_TRUE(back->has_truth);
  EXPECT_TRUE(back->has_error_norm);
  EXPECT_EQ(back->error_norm, *e.error_norm);
  EXPECT_EQ(back->interventions, 3);
  EXPECT_EQ(back->payload_mass, 1.0);
  EXPECT_FALSE(parameter_estimate_problem(*back)) << *parameter_estimate_problem(*back);

  arm_msgs::parameter_estimate_t no_truth;
  fill_parameter_estimate(no_truth, 0, 1, 0, "mrac_1dof", 0, 1, three_entries(), 0.0);
  EXPECT_FALSE(no_truth.has_truth);
  EXPECT_FALSE(no_truth.has_error_norm);
  EXPECT_TRUE(std::isnan(no_truth.error_norm));
  EXPECT_TRUE(std::isnan(no_truth.truth[0]));
  EXPECT_FALSE(parameter_estimate_problem(no_truth));
}

TEST(ParameterEstimateWire, FieldChecksNameWhatIsInconsistent) {
  arm_msgs::parameter_estimate_t good;
  fill_parameter_estimate(
      good, 0, 1, 0, "slotine_li", 0, 1,
      estimate_against(three_entries(), Eigen::VectorXd(Eigen::Vector3d(1.5, 0.3, 1.0))), 0.0);
  ASSERT_FALSE(parameter_estimate_problem(good));
  const auto problem = [&](auto change) {
    arm_msgs::parameter_estimate_t m = good;
    change(m);
    const auto p = parameter_estimate_problem(m);
    return p ? *p : std::string();
  };
  EXPECT_NE(problem([](auto& m) { m.num_entries = 4; }).find("num_entries"), std::string::npos);
  EXPECT_NE(problem([](auto& m) { m.estimate[1] = kNaN; }).find("estimate[1]"), std::string::npos);
  EXPECT_NE(problem([](auto& m) { m.has_truth = 0; }).find("has_truth"), std::string::npos);
  EXPECT_NE(problem([](auto& m) { m.error_norm = kNaN; }).find("error_norm"), std::string::npos);
  EXPECT_NE(problem([](auto& m) { m.error_norm = -1.0; }).find("negative"), std::string::npos);
  EXPECT_NE(problem([](auto& m) { m.names[2].clear(); }).find("names[2]"), std::string::npos);
  EXPECT_NE(problem([](auto& m) { m.interventions = -1; }).find("interventions"),
            std::string::npos);
  EXPECT_NE(problem([](auto& m) { m.law_name.clear(); }).find("law_name"), std::string::npos);
}

// The truth with an announced payload is model::with_point_mass of the robot file's model (the
// same function the plant uses); the belief's scale multiplies every parameter. Tolerance 1e-12:
// the parameters go through body_inertial and back (a division by the mass and a product).
TEST(ParameterEstimateWire, TruthAddsThePayloadAndTheBeliefAppliesTheModelError) {
  const model::Model robot = two_link();
  const Eigen::VectorXd p = model::parameters(robot);
  const Eigen::Vector3d com(0.0, 0.0, -0.26);
  const Eigen::VectorXd loaded = model::parameters(truth_model(robot, 1.0, com));
  Eigen::VectorXd expected = p;
  expected[10] += 1.0;          // link2.m
  expected[13] += -0.26;        // link2.m_cz
  expected[14] += 0.26 * 0.26;  // link2.Ixx about the body origin
  expected[17] += 0.26 * 0.26;  // link2.Iyy
  EXPECT_LT((loaded - expected).norm(), 1e-12);
  EXPECT_EQ(model::parameters(truth_model(robot, 0.0, com)), p);

  ModelError error;
  error.scale = 1.5;
  EXPECT_LT((model::parameters(controller_belief(robot, error)) - 1.5 * p).norm(), 1e-12);
  error.scale = 1.0;
  error.payload_mass = 1.0;
  error.payload_com = com;
  EXPECT_LT((model::parameters(controller_belief(robot, error)) - expected).norm(), 1e-12);
  error.scale = 0.0;
  EXPECT_THROW(controller_belief(robot, error), std::invalid_argument);
  error.scale = 1.0;
  error.payload_mass = -1.0;
  EXPECT_THROW(controller_belief(robot, error), std::invalid_argument);
  EXPECT_THROW(truth_model(robot, kNaN, com), std::invalid_argument);
}

}  // namespace
}  // namespace arm::controller
