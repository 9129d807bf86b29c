// A plugin whose one law (unitless_pd) loads but breaks a conformance rule: its parameter has no
// unit. arm-law-check must report describes_itself as FAIL naming the parameter, and exit 1.
#include <memory>

#include "arm/controller/plugin.hpp"

namespace {

using namespace arm::controller;  // NOLINT(google-build-using-namespace): a test's small law

class UnitlessPd final : public ControlLaw {
 public:
  std::string name() const override { return "unitless_pd"; }
  std::string description() const override { return "joint PD whose gain has no unit"; }
  std::string equation() const override { return "eq. 3"; }
  std::vector<ParameterSpec> parameter_specs() const override {
    return {{"kp", "", ParameterShape::kScalar, 0.0, 1e6, true, 10.0, "stiffness"}};
  }

 protected:
  Eigen::VectorXd on_compute(const JointState& s, const Reference& r) override {
    return -parameters().scalar("kp") * (s.q - r.q) - s.qd;
  }
  LyapunovReport on_lyapunov(const JointState& s, const Reference& r) override {
    LyapunovReport out;
    out.value = 0.5 * (s.q - r.q).squaredNorm();
    out.unit = "rad^2";
    out.equation = "none";
    out.reason = "claims nothing";
    return out;
  }
};

}  // namespace

ARM_CONTROLLER_PLUGIN_INTERFACE()

extern "C" ARM_CONTROLLER_PLUGIN_EXPORT void arm_controller_plugin_register(
    arm::controller::Registry* registry) {
  registry->add("unitless_pd", [] { return std::make_unique<UnitlessPd>(); });
}
