#include "arm/planner/ompl_support.hpp"

#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include <cmath>

namespace arm::planner {

namespace ob = ompl::base;

void seed_ompl(std::uint32_t seed) {
  const auto level = ompl::msg::getLogLevel();
  ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
  ompl::RNG::setSeed(seed);
  ompl::msg::setLogLevel(level);
}

void to_eigen(const ob::State* state, Eigen::VectorXd& q) {
  const double* values = state->as<ob::RealVectorStateSpace::StateType>()->values;
  for (Eigen::Index i = 0; i < q.size(); ++i) q[i] = values[i];
}

void from_eigen(const Eigen::VectorXd& q, ob::State* state) {
  double* values = state->as<ob::RealVectorStateSpace::StateType>()->values;
  for (Eigen::Index i = 0; i < q.size(); ++i) values[i] = q[i];
}

ArmValidityChecker::ArmValidityChecker(const ob::SpaceInformationPtr& si, CollisionChecker& checker)
    : ob::StateValidityChecker(si), checker_(&checker), q_(checker.model().dof()) {}

bool ArmValidityChecker::isValid(const ob::State* state) const {
  to_eigen(state, q_);
  return checker_->is_valid(q_);
}

ArmMotionValidator::ArmMotionValidator(const ob::SpaceInformationPtr& si, CollisionChecker& checker)
    : ob::MotionValidator(si),
      checker_(&checker),
      q0_(checker.model().dof()),
      q1_(checker.model().dof()) {}

bool ArmMotionValidator::checkMotion(const ob::State* s1, const ob::State* s2) const {
  to_eigen(s1, q0_);
  to_eigen(s2, q1_);
  const bool ok = checker_->motion_valid(q0_, q1_);
  if (ok) {
    ++valid_;
  } else {
    ++invalid_;
  }
  return ok;
}

bool ArmMotionValidator::checkMotion(const ob::State* s1, const ob::State* s2,
                                     std::pair<ob::State*, double>& last_valid) const {
  to_eigen(s1, q0_);
  to_eigen(s2, q1_);
  double fraction = 0.0;
  const bool ok = checker_->motion_valid(q0_, q1_, &fraction);
  if (ok) {
    ++valid_;
    return true;
  }
  ++invalid_;
  last_valid.second = fraction;
  if (last_valid.first != nullptr)
    si_->getStateSpace()->interpolate(s1, s2, fraction, last_valid.first);
  return false;
}

ob::SpaceInformationPtr make_space_information(CollisionChecker& checker) {
  const auto& model = checker.model();
  const auto n = static_cast<unsigned int>(model.dof());
  auto space = std::make_shared<ob::RealVectorStateSpace>(n);
  ob::RealVectorBounds bounds(n);
  for (unsigned int i = 0; i < n; ++i) {
    const auto& joint = model.bodies[i].joint;
    bounds.setLow(i, std::isfinite(joint.lower) ? joint.lower : -M_PI);
    bounds.setHigh(i, std::isfinite(joint.upper) ? joint.upper : M_PI);
    space->setDimensionName(i, joint.name);
  }
  space->setBounds(bounds);
  auto si = std::make_shared<ob::SpaceInformation>(space);
  si->setStateValidityChecker(std::make_shared<ArmValidityChecker>(si, checker));
  si->setMotionValidator(std::make_shared<ArmMotionValidator>(si, checker));
  si->setup();
  return si;
}

std::vector<std::string> planner_parameter_names(const ob::Planner& planner) {
  std::vector<std::string> names;
  planner.params().getParamNames(names);
  return names;
}

}  // namespace arm::planner
