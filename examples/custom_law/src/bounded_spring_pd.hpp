// bounded_spring_pd: PD plus gravity cancellation with a spring whose torque is bounded, a law
// written outside the project and loaded into arm-controller as a plugin (plugin.cpp).
#pragma once

#include <memory>

#include "arm/controller/control_law.hpp"

namespace custom_law {

/// The law's registry name.
inline constexpr const char* kBoundedSpringPd = "bounded_spring_pd";

std::unique_ptr<arm::controller::ControlLaw> make_bounded_spring_pd();

}  // namespace custom_law
