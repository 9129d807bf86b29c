// The bridge to OMPL: the joint space with the joint limits as bounds, the collision checker as
// OMPL's state validity checker and motion validator, and the planners by name. Used by the
// motion planner and by the benchmark's plain-OMPL peer (so both plan with the same checker).
#pragma once

#include <ompl/base/MotionValidator.h>
#include <ompl/base/Planner.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/StateValidityChecker.h>

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "arm/planner/collision_checker.hpp"

namespace arm::planner {

/// OMPL state validity: joint limits and CollisionChecker::in_collision.
class ArmValidityChecker : public ompl::base::StateValidityChecker {
 public:
  ArmValidityChecker(const ompl::base::SpaceInformationPtr& si, CollisionChecker& checker);
  bool isValid(const ompl::base::State* state) const override;

 private:
  CollisionChecker* checker_;
  mutable Eigen::VectorXd q_;
};

/// OMPL motion validation: CollisionChecker::motion_valid (certified spacing, see its header)
/// instead of OMPL's fixed fraction of the space's extent.
class ArmMotionValidator : public ompl::base::MotionValidator {
 public:
  ArmMotionValidator(const ompl::base::SpaceInformationPtr& si, CollisionChecker& checker);
  bool checkMotion(const ompl::base::State* s1, const ompl::base::State* s2) const override;
  bool checkMotion(const ompl::base::State* s1, const ompl::base::State* s2,
                   std::pair<ompl::base::State*, double>& last_valid) const override;

 private:
  CollisionChecker* checker_;
  mutable Eigen::VectorXd q0_, q1_;
};

/// A RealVectorStateSpace with the checker's model's joint limits as bounds (infinite limits
/// become [-pi, pi]) and the checker installed as validity checker and motion validator; set up.
/// The checker must outlive the returned object.
ompl::base::SpaceInformationPtr make_space_information(CollisionChecker& checker);

/// A planner by name (planner_registry.hpp); throws std::invalid_argument naming the known
/// ones for an unknown name.
ompl::base::PlannerPtr make_planner(const std::string& name,
                                    const ompl::base::SpaceInformationPtr& si);

/// The names of a planner's parameters (its ParamSet).
std::vector<std::string> planner_parameter_names(const ompl::base::Planner& planner);

/// ompl::RNG::setSeed without its log line: the RNG seed is process-wide, and OMPL logs an error
/// whenever generators already exist, but it still reseeds the generator of seeds, so every
/// generator created afterwards (a query's planner, samplers, simplifier) is determined by it.
void seed_ompl(std::uint32_t seed);

/// Copy between an OMPL real-vector state and an Eigen vector.
void to_eigen(const ompl::base::State* state, Eigen::VectorXd& q);
void from_eigen(const Eigen::VectorXd& q, ompl::base::State* state);

}  // namespace arm::planner
