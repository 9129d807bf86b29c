#include "reference_in_force.hpp"

#include <utility>

namespace arm::controller {

bool not_newer(const wire::ReferenceKey& k, const wire::ReferenceKey& held) {
  return k.sender_id == held.sender_id && k.trajectory_id == held.trajectory_id &&
         k.version <= held.version;
}

Reference ReferenceInForce::at(std::int64_t utime) {
  Reference ref;
  if (knots_.empty()) {
    ref.q = set_point_;
    ref.qd = Eigen::VectorXd::Zero(dof_);
    ref.qdd = Eigen::VectorXd::Zero(dof_);
    return ref;
  }
  if (start_utime_ == 0) start_utime_ = utime;  // "start now"
  const double t = static_cast<double>(utime - start_utime_) * 1e-6;
  return sample_trajectory(knots_, interpolation_, t);
}

void ReferenceInForce::hold(const Eigen::VectorXd& q) {
  set_point_ = q;
  ++generation_;
  knots_.clear();
  sender_ = 0;
  trajectory_id_ = 0;
  version_ = -1;
  stepped_ = false;
  changed_ = true;
}

bool ReferenceInForce::take(PreparedReference p) {
  if (not_newer({p.sender_id, p.trajectory_id, p.version}, key())) return false;
  sender_ = p.sender_id;
  trajectory_id_ = p.trajectory_id;
  version_ = p.version;
  start_utime_ = p.start_utime;
  speed_bound_ = p.speed_bound;
  interpolation_ = p.interpolation;
  knots_ = std::move(p.knots);
  stepped_ = false;
  if (interpolation_ == Interpolation::kHold) {
    for (const TrajectoryKnot& k : knots_) stepped_ = stepped_ || k.q != knots_.front().q;
  }
  changed_ = true;
  return true;
}

}  // namespace arm::controller
