// The conformance checks every control law must pass, built-in or a plugin's: one library that
// the conformance test suite (tests/controller/conformance_test.cpp) and arm-law-check
// (--plugin lib.so) both run, so that the checks live once.
//
//   ConformanceOptions o{arm::model::robot_search_path("")};
//   LawConformance c = check_law(registry, "my_law", o);
//   for (const CheckResult& r : c.checks) ... r.check, r.passed, r.failures
//
// The checks, on the shipped robots (rigid plant: motors, friction, saturation and hard stops
// off, Koditschek (1987)'s eq. 15):
//   describes_itself         name() is the registered name, description and equation given,
//                            parameters named with unit, description and a default in range;
//                            compute() before activate() throws ControlError
//   defaults_valid           with its defaults the law configures on a shipped robot (the
//                            2-link arm, else the 1-DOF pendulum), and a refusal names the robot
//   refuses_bad_parameters   NaN, Inf, empty, out of range, wrong size, indefinite and asymmetric
//                            matrices, bad "name[j]" keys refused naming the parameter, the old
//                            configuration kept; a wrong-sized state refused naming state.q
//   bumpless_activation      taking over a moving arm adds no jump of its own (memoryless laws:
//                            the first command equals the running law's to 1e-12 relative)
//   closed_loop              6 s towards a set point from a moving start: V finite, the arm
//                            settles, the node's judgement never CERT_VIOLATED and certified from
//                            a time on or never; when certified, the error falls 100x, V never
//                            rises by more than 1e-6 V(0) and the predicted V' integrates to the
//                            change of V within 1e-2 V(0) (why these tolerances: conformance.cpp)
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "arm/controller/registry.hpp"

namespace arm::controller {

struct ConformanceOptions {
  /// Where the shipped robots (pendulum_1dof, planar_2link, puma560, panda) are found.
  std::vector<std::filesystem::path> robot_dirs;
};

struct CheckResult {
  std::string check;  ///< one of conformance_checks()
  bool passed = true;
  std::vector<std::string> failures;  ///< what failed, each naming the value or parameter
  std::vector<std::string> notes;     ///< what was measured (robot, errors, V)
};

/// What the closed_loop check saw of the certificate (the conformance suite compares it with its
/// table of the built-in laws' expected certificates).
struct CertificateOutcome {
  std::optional<double> certified_from;  ///< [s] first certified report; none: never certified
  std::vector<std::string> reasons;      ///< the distinct reasons of the uncertified reports
  std::string robot;                     ///< the robot it ran on
};

struct LawConformance {
  std::string law;
  std::vector<CheckResult> checks;
  CertificateOutcome certificate;
  [[nodiscard]] bool passed() const;
};

/// The check names, in the order check_law runs them.
const std::vector<std::string>& conformance_checks();

/// One check of `law` (a name in `registry`); an unknown check or law is a failed result that
/// says so. `outcome`, if given, receives the closed_loop check's certificate outcome.
CheckResult run_check(const Registry& registry, const std::string& law, const std::string& check,
                      const ConformanceOptions& options, CertificateOutcome* outcome = nullptr);

/// Every check of `law`, in order.
LawConformance check_law(const Registry& registry, const std::string& law,
                         const ConformanceOptions& options);

}  // namespace arm::controller
