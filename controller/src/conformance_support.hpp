// What the conformance checks share (internal to arm_law_conformance): a recorder of one check's
// failures and the robot a law runs on (the closed loop is arm/controller/closed_loop.hpp).
#pragma once

#include <Eigen/Core>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "arm/controller/closed_loop.hpp"
#include "arm/controller/conformance.hpp"
#include "arm/model/loaders.hpp"

namespace arm::controller::conformance {

/// Collects one check's failures (each a sentence naming what failed) and notes.
class Recorder {
 public:
  explicit Recorder(std::string check) { result_.check = std::move(check); }
  /// Records `what` as a failure unless `ok`; returns `ok`.
  bool expect(bool ok, const std::string& what);
  void note(std::string text) { result_.notes.push_back(std::move(text)); }
  [[nodiscard]] CheckResult result() const { return result_; }

 private:
  CheckResult result_;
};

/// The law's context on `robot`: its model is the robot's, the robot model too, dt the plant's.
ControlContext context_for(const model::RobotDescription& robot);

/// The robot a law runs on in these checks: the 2-link arm in a vertical plane (gravity, coupled
/// M(q)) if the law accepts it with its defaults, else the horizontal pendulum (LTI-only laws).
/// The law is left configured on it. nullopt (and a failure recorded) if neither.
struct Accepted {
  model::RobotDescription robot;
  ControlContext context;
};
std::optional<Accepted> accepting_robot(ControlLaw& law, const ConformanceOptions& options,
                                        Recorder& rec);

// The checks (conformance.hpp says what each checks).
CheckResult describes_itself(const Registry& registry, const std::string& law,
                             const ConformanceOptions& options);
CheckResult defaults_valid(const Registry& registry, const std::string& law,
                           const ConformanceOptions& options);
CheckResult refuses_bad_parameters(const Registry& registry, const std::string& law,
                                   const ConformanceOptions& options);
CheckResult bumpless_activation(const Registry& registry, const std::string& law,
                                const ConformanceOptions& options);
CheckResult closed_loop(const Registry& registry, const std::string& law,
                        const ConformanceOptions& options, CertificateOutcome* outcome);

}  // namespace arm::controller::conformance
