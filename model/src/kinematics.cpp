#include "arm/model/kinematics.hpp"

#include <Eigen/Geometry>
#include <string>

#include "arm/model/dynamics.hpp"
#include "spatial.hpp"

namespace arm::model {

namespace detail {

void update_joint_transforms(const Model& model, Data& data, const Eigen::VectorXd& q) {
  for (int i = 0; i < model.dof(); ++i) {
    const Joint& j = model.bodies[i].joint;
    const Eigen::Matrix3d r0 = j.origin.linear();
    if (j.type == JointType::kRevolute) {
      data.parent_R_body[i] = r0 * Eigen::AngleAxisd(q[i], j.axis).toRotationMatrix();
      data.parent_p_body[i] = j.origin.translation();
    } else {
      data.parent_R_body[i] = r0;
      data.parent_p_body[i] = j.origin.translation() + r0 * (j.axis * q[i]);
    }
  }
}

void forward_pass(const Model& model, Data& data, const Eigen::VectorXd& qd,
                  const Eigen::VectorXd& qdd, bool with_gravity) {
  const Eigen::Vector3d base_accel =
      with_gravity ? Eigen::Vector3d(-model.gravity) : Eigen::Vector3d::Zero();
  for (int i = 0; i < model.dof(); ++i) {
    const Body& b = model.bodies[i];
    const Eigen::Matrix3d& r = data.parent_R_body[i];
    const Eigen::Vector3d& p = data.parent_p_body[i];
    Eigen::Vector3d w = Eigen::Vector3d::Zero();
    Eigen::Vector3d v = Eigen::Vector3d::Zero();
    Eigen::Vector3d al = Eigen::Vector3d::Zero();
    Eigen::Vector3d a = base_accel;
    if (b.parent >= 0) {
      const Eigen::Vector3d& wp = data.omega[b.parent];
      const Eigen::Vector3d& alp = data.alpha[b.parent];
      w = wp;
      v = data.velocity[b.parent] + wp.cross(p);
      al = alp;
      a = data.accel[b.parent] + alp.cross(p) + wp.cross(wp.cross(p));
    }
    w = r.transpose() * w;
    v = r.transpose() * v;
    al = r.transpose() * al;
    a = r.transpose() * a;
    const Eigen::Vector3d& s = b.joint.axis;
    if (b.joint.type == JointType::kRevolute) {
      al += s * qdd[i] + w.cross(s * qd[i]);  // w is still the parent's rate here
      w += s * qd[i];
    } else {
      v += s * qd[i];
      a += s * qdd[i] + 2.0 * w.cross(s * qd[i]);
    }
    data.omega[i] = w;
    data.velocity[i] = v;
    data.alpha[i] = al;
    data.accel[i] = a;
  }
}

}  // namespace detail

const std::vector<Eigen::Isometry3d>& forward_kinematics(const Model& model, Data& data,
                                                         const Eigen::VectorXd& q) {
  check_joint_vector(model, q, "q");
  detail::update_joint_transforms(model, data, q);
  for (int i = 0; i < model.dof(); ++i) {
    Eigen::Isometry3d local = Eigen::Isometry3d::Identity();
    local.linear() = data.parent_R_body[i];
    local.translation() = data.parent_p_body[i];
    const int parent = model.bodies[i].parent;
    data.world_T_body[i] = parent < 0 ? local : data.world_T_body[parent] * local;
  }
  return data.world_T_body;
}

Eigen::Isometry3d frame_pose(const Model& model, Data& data, const Eigen::VectorXd& q, int frame) {
  const Frame& f = model.frames.at(frame);
  forward_kinematics(model, data, q);
  return f.body < 0 ? f.offset : data.world_T_body[f.body] * f.offset;
}

Eigen::Isometry3d end_effector_pose(const Model& model, Data& data, const Eigen::VectorXd& q) {
  return frame_pose(model, data, q, model.end_effector);
}

const Eigen::MatrixXd& end_effector_jacobian(const Model& model, Data& data,
                                             const Eigen::VectorXd& q) {
  const Eigen::Isometry3d ee = end_effector_pose(model, data, q);
  data.jacobian.setZero();
  for (int j = model.end_effector_frame().body; j >= 0; j = model.bodies[j].parent) {
    const Eigen::Isometry3d& t = data.world_T_body[j];
    const Eigen::Vector3d z = t.linear() * model.bodies[j].joint.axis;
    if (model.bodies[j].joint.type == JointType::kRevolute) {
      data.jacobian.col(j).head<3>() = z.cross(ee.translation() - t.translation());
      data.jacobian.col(j).tail<3>() = z;
    } else {
      data.jacobian.col(j).head<3>() = z;
    }
  }
  return data.jacobian;
}

void point_jacobian(const Model& model, const Data& data, int body,
                    const Eigen::Vector3d& offset_in_body, Eigen::Ref<Eigen::MatrixXd> out) {
  if (out.rows() != 3 || out.cols() != model.dof()) {
    throw ModelError("point_jacobian: out must be 3 x " + std::to_string(model.dof()) + ", got " +
                     std::to_string(out.rows()) + " x " + std::to_string(out.cols()));
  }
  if (body < -1 || body >= model.dof()) {
    throw ModelError("point_jacobian: body " + std::to_string(body) + " is not in [-1, " +
                     std::to_string(model.dof()) + ")");
  }
  out.setZero();
  if (body < 0) return;
  const Eigen::Vector3d point = data.world_T_body[body] * offset_in_body;
  for (int j = body; j >= 0; j = model.bodies[j].parent) {
    const Eigen::Isometry3d& t = data.world_T_body[j];
    const Eigen::Vector3d z = t.linear() * model.bodies[j].joint.axis;
    if (model.bodies[j].joint.type == JointType::kRevolute) {
      out.col(j) = z.cross(point - t.translation());
    } else {
      out.col(j) = z;
    }
  }
}

Vector6d jacobian_dot_times_velocity(const Model& model, Data& data, const Eigen::VectorXd& q,
                                     const Eigen::VectorXd& qd) {
  check_joint_vector(model, qd, "qd");
  const Frame& f = model.end_effector_frame();
  Vector6d out = Vector6d::Zero();
  if (f.body < 0) return out;
  forward_kinematics(model, data, q);
  detail::forward_pass(model, data, qd, data.zero, /*with_gravity=*/false);
  const Eigen::Vector3d r = f.offset.translation();
  const Eigen::Vector3d& w = data.omega[f.body];
  const Eigen::Vector3d& al = data.alpha[f.body];
  const Eigen::Vector3d a = data.accel[f.body] + al.cross(r) + w.cross(w.cross(r));
  const Eigen::Matrix3d world_r = data.world_T_body[f.body].linear();
  out.head<3>() = world_r * a;
  out.tail<3>() = world_r * al;
  return out;
}

}  // namespace arm::model
