#include "arm/controller/conformance.hpp"

#include <fmt/format.h>

#include <algorithm>

#include "conformance_support.hpp"

namespace arm::controller {

bool LawConformance::passed() const {
  return std::all_of(checks.begin(), checks.end(), [](const CheckResult& c) { return c.passed; });
}

const std::vector<std::string>& conformance_checks() {
  static const std::vector<std::string> names = {"describes_itself", "defaults_valid",
                                                 "refuses_bad_parameters", "bumpless_activation",
                                                 "closed_loop"};
  return names;
}

CheckResult run_check(const Registry& registry, const std::string& law, const std::string& check,
                      const ConformanceOptions& options, CertificateOutcome* outcome) {
  namespace c = conformance;
  CheckResult failed;
  failed.check = check;
  failed.passed = false;
  if (!registry.contains(law)) {
    failed.failures.push_back(fmt::format("no law '{}' in the registry", law));
    return failed;
  }
  try {
    if (check == "describes_itself") return c::describes_itself(registry, law, options);
    if (check == "defaults_valid") return c::defaults_valid(registry, law, options);
    if (check == "refuses_bad_parameters") return c::refuses_bad_parameters(registry, law, options);
    if (check == "bumpless_activation") return c::bumpless_activation(registry, law, options);
    if (check == "closed_loop") return c::closed_loop(registry, law, options, outcome);
  } catch (const std::exception& e) {
    failed.failures.push_back(fmt::format("threw: {}", e.what()));
    return failed;
  }
  failed.failures.push_back(fmt::format("no check '{}'", check));
  return failed;
}

LawConformance check_law(const Registry& registry, const std::string& law,
                         const ConformanceOptions& options) {
  LawConformance out;
  out.law = law;
  for (const auto& check : conformance_checks()) {
    out.checks.push_back(run_check(registry, law, check, options, &out.certificate));
  }
  return out;
}

}  // namespace arm::controller
