// The linear-in-parameters form of the dynamics (Koditschek (1987), sec. 5.3):
// tau = Y(q, q', q'') p, where p stacks ten inertial parameters per body, in body order:
//   p_i = [m, m cx, m cy, m cz, Ixx, Ixy, Ixz, Iyy, Iyz, Izz]
// with c the COM in the body frame and I the rotational inertia about the body-frame ORIGIN
// (not the COM), body axes. In these coordinates the dynamics are linear in p.
#pragma once

#include <Eigen/Core>
#include <string>

#include "arm/model/data.hpp"
#include "arm/model/model.hpp"

namespace arm::model {

inline constexpr int kParametersPerBody = 10;

/// The regressor Y(q, q', q''), dof x 10 dof; result in data.regressor.
const Eigen::MatrixXd& regressor(const Model& model, Data& data, const Eigen::VectorXd& q,
                                 const Eigen::VectorXd& qd, const Eigen::VectorXd& qdd);

/// The model's inertial parameters p (10 dof entries).
Eigen::VectorXd parameters(const Model& model);

/// A copy of the model with its inertial parameters replaced by p, for a controller that
/// holds an estimate p-hat. Throws ModelError naming the body if p has the wrong size or is
/// not usable: non-finite, negative mass, a first moment without mass, or an inertia about the
/// COM with a negative principal moment. (Weaker than is_physically_consistent, so that the
/// idealised zero-mass bodies of published tables can be represented.)
Model with_parameters(const Model& model, const Eigen::VectorXd& p);

/// A copy of the model with a point mass `mass` [kg] at `com` [m] (body `body`'s frame) added to
/// body `body`: in the ten parameters of that body, m += mass, m c += mass com, and the inertia
/// about the body origin += mass (|com|^2 1 - com com^T) (the point's own inertia about the
/// origin). The other bodies are unchanged. Throws ModelError for a body index out of range, a
/// negative or non-finite mass or a non-finite com (a mass of 0 returns an equal model).
Model with_point_mass(const Model& model, int body, double mass, const Eigen::Vector3d& com);

/// Ten parameters of one body from its Inertial, and back.
Eigen::Matrix<double, kParametersPerBody, 1> body_parameters(const Inertial& inertial);
Inertial body_inertial(const Eigen::Matrix<double, kParametersPerBody, 1>& p);

/// True if the ten parameters describe a rigid body: mass > 0 and the inertia about the COM
/// positive definite and obeying the triangle inequalities. Otherwise false, with the reason.
bool is_physically_consistent(const Eigen::Matrix<double, kParametersPerBody, 1>& p,
                              std::string* reason = nullptr);

}  // namespace arm::model
