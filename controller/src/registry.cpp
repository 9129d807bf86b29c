#include "arm/controller/registry.hpp"

#include <fmt/format.h>

#include "adaptive_support.hpp"
#include "law_support.hpp"

namespace arm::controller {

void Registry::add(const std::string& name, LawFactory factory) {
  if (name.empty()) throw ControlError("a law needs a name");
  if (factories_.count(name) != 0) throw ControlError(fmt::format("law '{}' exists", name));
  factories_.emplace(name, std::move(factory));
}

std::vector<std::string> Registry::names() const {
  std::vector<std::string> out;
  out.reserve(factories_.size());
  for (const auto& entry : factories_) out.push_back(entry.first);
  return out;
}

bool Registry::contains(const std::string& name) const { return factories_.count(name) != 0; }

std::unique_ptr<ControlLaw> Registry::create(const std::string& name) const {
  const auto it = factories_.find(name);
  if (it == factories_.end()) {
    std::string known;
    for (const auto& entry : factories_) known += (known.empty() ? "" : ", ") + entry.first;
    throw ControlError(fmt::format("unknown law '{}'; known laws: {}", name, known));
  }
  return it->second();
}

const Registry& default_registry() {
  static const Registry registry = [] {
    Registry r;
    r.add("open_loop_impulse", detail::make_open_loop_impulse);
    r.add("pd_setpoint", detail::make_pd_setpoint);
    r.add("pd_gravity", detail::make_pd_gravity);
    r.add("pole_placement", detail::make_pole_placement);
    r.add("computed_torque", detail::make_computed_torque);
    r.add("inverse_dynamics_pd", detail::make_inverse_dynamics_pd);
    r.add("pd_tracking", detail::make_pd_tracking);
    r.add("inertia_square_root", detail::make_inertia_square_root);
    r.add("resolved_acceleration", detail::make_resolved_acceleration);
    r.add("gradient", detail::make_gradient);
    r.add("mrac_1dof", detail::make_mrac_1dof);
    r.add("adaptive_gravity_pd", detail::make_adaptive_gravity_pd);
    r.add("adaptive_computed_torque", detail::make_adaptive_computed_torque);
    r.add("craig_hsu_sastry", detail::make_craig_hsu_sastry);
    r.add("slotine_li", detail::make_slotine_li);
    r.add("tomei_adaptive_pd", detail::make_tomei_adaptive_pd);
    return r;
  }();
  return registry;
}

}  // namespace arm::controller
