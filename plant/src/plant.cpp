// Kept whole: the step's stages are members of one Plant::Impl and share its per-step state.
// The plant's step: the actuator layer turns the held input into motor torques, Bullet's
// InverseDynamics tree gives the links' M(q) and bias forces, the plant solves the links' new
// velocities with the joint-space impulses of the transmissions, friction and hard stops, Bullet
// advances the positions, then the sensor layer measures.
//
// Actuator model per joint (Koditschek (1987), sec. 3.2):
//   DC motor (eq. 17):  K_tau i = torque on the rotor;  i = (v - K_b w_m) / R_a  without
//     inductance, or  L_a di/dt + R_a i + K_b w_m = v  with it (3.2.2), integrated exactly over
//     each step with w_m held (the electrical time constant L_a / R_a may be far below dt).
//   Torque mode through an ideal current amplifier: i = tau / (N K_tau), limited by the current
//     limit and by the voltage it can apply (R_a i + K_b w_m within the limit).
//   Rotor: its own state (r, r'), a plant state beside Bullet's links, with the diagonal rotor
//     inertia M_m of eq. 18: Koditschek (1987)'s model (like Spong's reduced flexible-joint model,
//     M. W. Spong, "Modeling and control of elastic joint robots", ASME J. Dyn. Syst. Meas. Control
//     109(4), 1987, assumption that the rotor's kinetic energy is that of its own spin) has no
//     gyroscopic coupling between rotor and link, so neither has the plant. Held in joint-side
//     units: theta = r / N, w = r' / N, inertia J_r = N^2 J_m.
//   Flexible transmission (eq. 18): tau_s = K_t (theta - q) + B_t (w - q') on the link, -tau_s
//     on the rotor (joint side). Integrated by the trapezoidal rule (implicit, A-stable, and for
//     an undamped spring energy-conserving, so the stiff spring needs no sub-steps; E. Hairer,
//     G. Wanner, "Solving ODEs II", 2nd ed., Springer 1996, IV.3: the trapezoidal rule is
//     A-stable): the step's transmission impulse p = h (K_t (d + d+) / 2 + B_t (d' + d'+) / 2)
//     with d = theta - q and d+ = d + h (d' + d'+) / 2, solved together with the links'
//     response M(q)^-1 and the rotors' 1 / J_r:
//       (E + R + A) p = b = C^-1 K_t d + d' + d'_free,  C = h K_t / 4 + B_t / 2,  E = C^-1 / h,
//     A = M^-1, R = diag(1 / J_r), d'_free the relative speed the step would reach without p.
//     A is never formed. With D = E + R (diagonal) and K = M + D^-1,
//       K^-1 D^-1 (D + A) = K^-1 (I + D^-1 A) = K^-1 (M + D^-1) M^-1 = A,
//     so A (D + A)^-1 = K^-1 D^-1 and the links' velocity change is A p = K^-1 D^-1 b. M(q) is
//     Bullet's (its composite-rigid-body algorithm, BulletInverseDynamics:
//     bullet_tree_dynamics.hpp) and K is factored once per step (Cholesky). D^-1 = (E + 1 / J_r)^-1
//     is the rotor as the links feel it through the transmission: N^2 J_m for a rigid gear.
//   Rigid transmission: the same row with zero compliance (E = 0, d = 0): the impulse that
//     keeps w = q' (a bilateral velocity constraint), i.e. the rotor is the armature N^2 J_m of
//     eq. 17.
//   The links' free motion, from the same factor: Bullet's semi-implicit Euler step gives the
//     links v_free = v + h A phi before any impulse, phi = tau_link - bias(q, v) with
//     bias = B(q, v) v + k(q) (eq. 15's velocity products and gravity: the tree's Newton-Euler
//     pass at q'' = 0) and tau_link the joint torques without motors (0 with them). v_free is
//     never formed. With b0 = b + h A phi = C^-1 K_t d + d' + w_free - v (the row's right side at
//     the links' start speed v), the links' velocity after the transmission rows is
//       v_free + K^-1 D^-1 b = v + K^-1 D^-1 b0 + (I - K^-1 D^-1) h A phi,
//     and I - K^-1 D^-1 = K^-1 (K - D^-1) = K^-1 M, so (I - K^-1 D^-1) A = K^-1:
//       v_row = v + K^-1 (D^-1 b0 + h phi):
//     one solve with the factor of K (the rows' own, now formed every step, also without motors
//     or rows); no M^-1, no second factorisation. Without motors D^-1 = 0 and K = M:
//     v_row = v + h M^-1 phi, Bullet's velocity step itself. (Bullet's own step gets v_free from
//     an articulated-body pass instead: O(n), but on the 7-DOF Panda 25.3k instructions against
//     the Newton-Euler pass's 7.9k, whose position kinematics the CRBA then reuses, 2.6k fewer
//     for it: callgrind, bench/plant_bench.cpp.)
//   Friction at the joint (Armstrong-Helouvry, Dupont, Canudas de Wit, Automatica 30(7), 1994,
//     eq. for the Stribeck curve): F(v) = F_c + (F_s - F_c) exp(-(v / v_s)^2) + b |v|, imposed as
//     the bound of a velocity-level joint constraint (time-stepping friction after Stewart and
//     Trinkle, IJNME 39, 1996; Anitescu and Potra, Nonlinear Dynamics 14, 1997): the step's
//     friction impulse f in [-h F, h F] makes q'+ = 0 if it can (the joint sticks exactly below
//     breakaway) and is at its bound, against the motion, otherwise. Koditschek (1987)'s
//     delta-function stiction cannot be integrated literally; this is its standard time-stepping
//     form.
//   Hard stops: a unilateral velocity row per joint near a limit, q'+ >= (q_min - q) / h (and
//     the mirror at q_max), impulse >= 0: the step ends on the limit, not past it (a speculative
//     stop, the contact form of Stewart and Trinkle); a joint found past a limit (set there) is
//     pulled back by 0.2 of the overlap per step, Bullet's default joint-limit ERP.
//   Friction and stop rows see the links through W = A - A (E + R + A)^-1 A = A - K^-1 D^-1 A =
//     K^-1 (K - D^-1) A = K^-1 (the links' response with the transmissions eliminated;
//     (M + N^2 J_m)^-1 for rigid gears, M^-1 without motors), from the same factor: a box LCP
//     (M. Anitescu, F. Potra, "Formulating dynamic multi-rigid-body contact problems with
//     friction as solvable linear complementarity problems", Nonlinear Dynamics 14, 1997) on at
//     most 2 n joint-space rows, solved by projected Gauss-Seidel warm-started from the previous
//     step (the method of Bullet's own constraint solver), then an exact re-solve of the rows
//     inside their bounds (see polish_rows). The transmission impulses follow per joint from the
//     final link velocities.
//   Contact (plant.contact; contact_world.hpp): at the step's start Bullet's narrow phase gives
//     the points where a link's shape is within `distance` of an obstacle, the base's shapes or
//     a non-adjacent link, with normal n (towards the link) and signed distance phi. Each point
//     is a unilateral row J_n q'+ >= -phi / h (recovery * (overlap - slop) / h when the shapes
//     overlap), impulse >= 0, J_n = n^T (J_link - J_other) from the model's point Jacobians: the
//     linearised non-penetration of Stewart and Trinkle (IJNME 39, 1996), inelastic; with
//     friction two tangent rows J_t q'+ = 0 within |impulse| <= mu (normal impulse). They join
//     the friction and stop rows' box LCP on W = K^-1 through W J^T and J W J^T (setup_contacts,
//     prepare_contact_rows), so the rotors behind rigid gears are stopped with the links. A
//     step without contact rows runs exactly the operations it ran before contact existed.
//   RK4 (plant.integrator: rk4): the term h K^-1 (D^-1 b0 / h + phi) above is the first stage of
//     fourth-order Runge-Kutta-Nystrom (rk4_stages) on K(q) q'' = tau_link + g - bias(q, q'),
//     g = D^-1 b0 / h the transmission rows' torque held over the step at its implicit value
//     (for a rigid gear, exactly the motor torque: b0 = h tau_m / J_r); three more stages
//     evaluate K and bias at its stage states (Bullet's tree at given (q, q'), the multibody
//     untouched; the third at the second's position, bias only). The friction and stop rows then
//     act as impulses at the step's start on W = K(q)^-1 (u = v_rk4 + W f, positions q + dq_rk4 +
//     h W f), except that a joint with a stop row, or stuck by friction, takes q + h u: it ends
//     within its limit, or exactly where it stood; in a step where a contact row carried an
//     impulse every joint takes q + h u, the position the contact rows bound. The transmissions,
//     the motor electrics and the rotors' update are those of the semi-implicit step.
#include "arm/plant/plant.hpp"

#include <fmt/format.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>

#include "arm/model/kinematics.hpp"
#include "arm/model/parameters.hpp"
#include "bullet_arm.hpp"
#include "contact_world.hpp"

namespace arm::plant {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

// Projected Gauss-Seidel stops when no row changes its joint's speed by more than this in a
// sweep (or after solver_iterations sweeps) [rad/s]; far below any speed a sensor resolves.
constexpr double kSolverTolerance = 1e-13;
// A stop row is set up when the joint would end the step within this of its limit [rad]
// (a small speculative margin; rows whose joint ends farther away carry no impulse anyway).
constexpr double kStopMargin = 1e-6;
// Past a limit, the fraction of the overlap the stop removes per step (Bullet's default ERP for
// joint limits, btMultiBodyJointLimitConstraint).
constexpr double kStopRecovery = 0.2;

struct Joint {
  double gear = 1.0;
  bool motor = false, inductance = false, flexible = false, friction = false;
  model::MotorSpec m;
  model::TransmissionSpec t;
  model::FrictionSpec f;
  double v_max = kInf, i_max = kInf, tau_max = kInf;
  double rotor = 0.0;            // [kg m^2] N^2 J_m, the rotor seen at the joint
  double decay = 0.0;            // exp(-R_a h / L_a): the current's decay over a step (inductance)
  double compliance = 0.0;       // E of the transmission row (0: rigid)
  double deflection_gain = 0.0;  // C^-1 K_t of the transmission row [1 / s]
  double coupled_inertia = 0.0;  // [kg m^2] (E + 1 / J_r)^-1: the rotor as the links feel it
  double lower = -kInf, upper = kInf;  // hard stops [rad] (infinite: none)
};

Measurement sized(int n) {
  Measurement m;
  for (Eigen::VectorXd* v : {&m.q, &m.qd, &m.motor_q, &m.motor_qd, &m.tau_measured, &m.tau_applied,
                             &m.voltage_applied, &m.current}) {
    *v = Eigen::VectorXd::Zero(n);
  }
  m.joint_flags = Eigen::VectorXi::Zero(n);
  return m;
}

// One velocity row of the joint-space solve: it wants q'_joint = target with its impulse in
// [lo, hi] (friction: target 0, |impulse| <= h F; lower stop: target v_min, impulse >= 0).
struct Row {
  int joint = 0;
  double target = 0.0, lo = 0.0, hi = 0.0;
  double* impulse = nullptr;  // the warm-started impulse, kept per joint and kind
  bool stop = false;
};

// Rounds of the exact re-solve after projected Gauss-Seidel (see Impl::polish_rows).
constexpr int kPolishRounds = 4;

// A contact row of the joint-space solve: J u >= target for a normal row (impulse >= 0), J u =
// 0 within |impulse| <= mu * (its normal row's impulse) for a friction row. J is the row's
// column of contact_jt, W J^T its column of contact_wj, `mass` = J W J^T (the inverse of the
// effective mass the contact sees) [1 / kg]; 0 marks a row that cannot move (J W J^T ~ 0).
struct ContactRow {
  double target = 0.0, lo = 0.0, hi = 0.0, impulse = 0.0, mass = 0.0;
  int normal = -1;  // friction row: the index of its normal row; -1: a normal row
};

// A contact row whose J W J^T is below this [1 / kg] is dropped (a point on a joint axis, or a
// contact between two links that no joint moves apart): about 1e-12 of a 1 kg link's.
constexpr double kContactMassFloor = 1e-12;
// A contact whose normal speed per joint speed, |n^T J|, is at most this fraction of the
// point's whole speed per joint speed, |J| (Frobenius), is grazing and gets no rows: the joints
// can hardly move the point along its normal (within 3 degrees of every motion's plane), so its
// impulse, -J_n u / (J_n W J_n^T), grows as 1 / |J_n| and would be set by the round-off in
// Bullet's normal (1e-2 of it on a face tangent to a sphere), and Coulomb friction bounded by it
// would hold the arm where nothing pushes.
constexpr double kGrazing = 0.05;
// Relative diagonal added to the contact rows of the exact re-solve: several contact points can
// hold the same motion (four on a face, more rows than joints), so their block of the matrix is
// singular; this picks one of the impulse sets that solve it, and changes each row's speed by
// about 1e-9 of the correction.
constexpr double kContactRegularization = 1e-9;

// Dense Cholesky factorisation S = L L^T in place (lower triangle of the leading n x n block),
// and its solves: plain loops, because the n of an arm (<= ~10) is far below where Eigen's
// blocked kernels pay off.
void cholesky(Eigen::MatrixXd& s, Eigen::Index n) {
  for (Eigen::Index j = 0; j < n; ++j) {
    double d = s(j, j);
    for (Eigen::Index k = 0; k < j; ++k) d -= s(j, k) * s(j, k);
    d = std::sqrt(d);
    s(j, j) = d;
    for (Eigen::Index i = j + 1; i < n; ++i) {
      double v = s(i, j);
      for (Eigen::Index k = 0; k < j; ++k) v -= s(i, k) * s(j, k);
      s(i, j) = v / d;
    }
  }
}

// The same, returning false (the factor unusable) when a pivot is not positive.
bool cholesky_checked(Eigen::MatrixXd& s, Eigen::Index n) {
  for (Eigen::Index j = 0; j < n; ++j) {
    double d = s(j, j);
    for (Eigen::Index k = 0; k < j; ++k) d -= s(j, k) * s(j, k);
    if (!(d > 0.0) || !std::isfinite(d)) return false;
    d = std::sqrt(d);
    s(j, j) = d;
    for (Eigen::Index i = j + 1; i < n; ++i) {
      double v = s(i, j);
      for (Eigen::Index k = 0; k < j; ++k) v -= s(i, k) * s(j, k);
      s(i, j) = v / d;
    }
  }
  return true;
}

template <class Vector>
void forward_substitute(const Eigen::MatrixXd& l, Eigen::Index n, Vector&& x) {  // x := L^-1 x
  for (Eigen::Index i = 0; i < n; ++i) {
    double v = x[i];
    for (Eigen::Index k = 0; k < i; ++k) v -= l(i, k) * x[k];
    x[i] = v / l(i, i);
  }
}

void cholesky_solve(const Eigen::MatrixXd& l, Eigen::Index n, Eigen::VectorXd& x) {
  forward_substitute(l, n, x);  // then x := L^-T x
  for (Eigen::Index i = n - 1; i >= 0; --i) {
    double v = x[i];
    for (Eigen::Index k = i + 1; k < n; ++k) v -= l(k, i) * x[k];
    x[i] = v / l(i, i);
  }
}

// inverse := (L L^T)^-1 = L^-T L^-1 (all of the leading n x n block), with y := L^-1 on the way;
// both triangular, so only their nonzero parts are formed.
void cholesky_inverse(const Eigen::MatrixXd& l, Eigen::Index n, Eigen::MatrixXd& y,
                      Eigen::MatrixXd& inverse) {
  for (Eigen::Index c = 0; c < n; ++c) {
    y(c, c) = 1.0 / l(c, c);
    for (Eigen::Index i = c + 1; i < n; ++i) {
      double v = 0.0;
      for (Eigen::Index k = c; k < i; ++k) v -= l(i, k) * y(k, c);
      y(i, c) = v / l(i, i);
    }
  }
  for (Eigen::Index c = 0; c < n; ++c) {
    for (Eigen::Index r = c; r < n; ++r) {
      double v = 0.0;
      for (Eigen::Index k = r; k < n; ++k) v += y(k, r) * y(k, c);
      inverse(r, c) = v;
      inverse(c, r) = v;
    }
  }
}

}  // namespace

struct Plant::Impl {
  model::RobotDescription robot;  // robot.model: with the payload in force
  model::Model base_model;        // the robot file's
  Eigen::Vector3d gravity = Eigen::Vector3d::Zero();
  Payload payload;
  PlantOptions options;
  std::vector<Joint> joints;
  std::unique_ptr<detail::BulletArm> arm;
  int substeps = 1;
  std::int64_t steps = 0;
  // The actuator state beside Bullet's links: rotor angle and speed in joint-side units
  // (theta = r / N, w = r' / N), armature currents (a state when inductance is on).
  Eigen::VectorXd rotor_q, rotor_qd, current;
  // Friction and stop impulses of the last step, per joint (warm start) [N m s].
  Eigen::VectorXd friction_impulse, lower_impulse, upper_impulse;
  // Per-step workspaces, sized once (a step allocates nothing).
  // rhs: the transmission rows' right side b0 at the links' start speed (see the file comment);
  // bias: B(q, q') q' + k(q) from Bullet's tree.
  Eigen::VectorXd tau_link, q_start, v_start, bias, w_free, rhs, p, v_row, u, impulse;
  Eigen::VectorXd tau_applied, voltage, transmitted;
  // RK4 (Integrator::kRk4): the stage state and acceleration, the held torque, the sums.
  Eigen::VectorXd stage_q, stage_v, stage_a, stage_bias, held, v_sum, dq;
  Eigen::MatrixXd stage_mass;
  Eigen::VectorXi flags, stop_active, stuck;
  // k_chol: the Cholesky factor of K = M(q) + diag(coupled_inertia) (M(q) without motors), every
  // step; w_mat = K^-1, the links' response seen by the friction and stop rows.
  Eigen::MatrixXd k_chol, y_mat, w_mat, g_chol;
  Eigen::VectorXd g_rhs;
  std::vector<int> free_rows;
  Eigen::VectorXi joint_taken;
  std::vector<Row> rows;
  // Contact (see "Contact" in plant/README.md): the collision world (null with contact off), the
  // step's contact points, their frames (normal, two tangents) and rows: per contact its normal
  // row, then with friction its two tangent rows. contact_jt: the rows' J^T (n x rows);
  // contact_wj: W J^T. contact_active: a contact row carried an impulse this step.
  std::unique_ptr<detail::ContactWorld> contact_world;
  std::vector<ContactObstacle> obstacles;
  std::vector<detail::ContactPoint> contact_points;
  std::vector<Eigen::Matrix3d> contact_frames;  // columns: normal, tangent 1, tangent 2
  std::vector<int> contact_first_row;
  std::vector<ContactRow> contact_rows;
  std::vector<int> free_contact_rows;
  Eigen::MatrixXd contact_jt, contact_wj, jac_link, jac_other;
  bool contact_active = false;
  std::vector<Contact> contacts;
  Measurement truth, measured;
  std::vector<Measurement> delay_ring;  // the last delay_steps + 1 true states
  int ring_newest = 0, ring_count = 0;
  std::mt19937_64 rng;

  Impl(const model::RobotDescription& r, const PlantOptions& o)
      : robot(r), base_model(r.model), options(o), rng(o.sensors.seed) {}

  [[nodiscard]] int n() const { return robot.model.dof(); }

  void build() {
    const model::Model& m = robot.model;
    if (!(options.dt > 0.0) || !std::isfinite(options.dt)) {
      throw PlantError(
          fmt::format("plant dt must be a positive number of seconds, got {}", options.dt));
    }
    joints.resize(static_cast<std::size_t>(n()));
    for (int i = 0; i < n(); ++i) {
      const model::ActuatorSpec& a = robot.actuators[i];
      Joint& j = joints[i];
      j.gear = a.gear_ratio;
      if (options.motors) {
        if (!a.motor) {
          throw PlantError(fmt::format(
              "{}: joint '{}' has no motor data ({}), but the plant's motors are on; {} or set "
              "plant.motors: false",
              robot.file.string(), a.joint,
              robot.actuators_assumed ? "a bare URDF: ideal torque sources, ASSUMED"
                                      : fmt::format("actuators[{}].motor", i),
              robot.actuators_assumed ? "give a robot file with motor constants"
                                      : "add the motor constants"));
        }
        j.motor = true;
        j.m = *a.motor;
        if (j.m.torque_constant <= 0.0 || j.m.armature_resistance <= 0.0 ||
            j.m.rotor_inertia <= 0.0) {
          throw PlantError(
              fmt::format("{}: joint '{}': torque_constant, armature_resistance and "
                          "rotor_inertia must be > 0 for the motor layer",
                          robot.file.string(), a.joint));
        }
        j.inductance = options.inductance && j.m.armature_inductance > 0.0;
        j.flexible = options.flexible && a.transmission && a.transmission->stiffness > 0.0;
        if (j.flexible) j.t = *a.transmission;
        j.rotor = j.gear * j.gear * j.m.rotor_inertia;
      }
      j.friction = options.friction && a.friction.has_value();
      if (j.friction) j.f = *a.friction;
      if (options.saturation) {
        j.v_max = a.limits.voltage.value_or(kInf);
        j.i_max = a.limits.current.value_or(kInf);
        j.tau_max = a.limits.torque.value_or(m.bodies[i].joint.effort_limit);
      }
      const model::Joint& mj = m.bodies[i].joint;
      if (options.joint_limits) {
        j.lower = mj.lower;
        j.upper = mj.upper;
      }
    }
    gravity = options.gravity ? m.gravity : Eigen::Vector3d::Zero();
    arm = std::make_unique<detail::BulletArm>(m, gravity);
    // The trapezoidal transmission is A-stable: one physics step per dt unless asked otherwise.
    substeps = options.substeps > 0 ? options.substeps : 1;
    const double h = options.dt / substeps;
    for (Joint& j : joints) {
      if (!j.flexible) continue;
      const double c = h * j.t.stiffness / 4.0 + j.t.damping / 2.0;
      j.compliance = 1.0 / (h * c);
      j.deflection_gain = j.t.stiffness / c;
    }
    for (Joint& j : joints) {
      if (j.motor) j.coupled_inertia = 1.0 / (j.compliance + 1.0 / j.rotor);
    }
    for (Joint& j : joints) {
      if (j.inductance) j.decay = std::exp(-j.m.armature_resistance * h / j.m.armature_inductance);
    }
    const int dof = n();
    for (Eigen::VectorXd* v : {&rotor_q, &rotor_qd, &current, &friction_impulse, &lower_impulse,
                               &upper_impulse, &tau_link, &q_start, &v_start, &bias, &w_free, &rhs,
                               &p, &v_row, &u, &impulse, &tau_applied, &voltage, &transmitted}) {
      *v = Eigen::VectorXd::Zero(dof);
    }
    for (Eigen::VectorXd* v : {&stage_q, &stage_v, &stage_a, &stage_bias, &held, &v_sum, &dq}) {
      *v = Eigen::VectorXd::Zero(dof);
    }
    flags = Eigen::VectorXi::Zero(dof);
    stop_active = Eigen::VectorXi::Zero(dof);
    stuck = Eigen::VectorXi::Zero(dof);
    for (Eigen::MatrixXd* a : {&k_chol, &y_mat, &w_mat, &g_chol, &stage_mass}) {
      *a = Eigen::MatrixXd::Zero(dof, dof);
    }
    g_rhs = Eigen::VectorXd::Zero(dof);
    if (options.contact.enabled) {
      contact_world = std::make_unique<detail::ContactWorld>(m, options.contact);
      const int cap = detail::ContactWorld::kMaxContacts;
      const int row_cap = 3 * cap;
      contact_points.reserve(cap);
      contact_frames.reserve(cap);
      contact_first_row.reserve(cap);
      contacts.reserve(cap);
      contact_rows.reserve(row_cap);
      free_contact_rows.reserve(row_cap);
      contact_jt = Eigen::MatrixXd::Zero(dof, row_cap);
      contact_wj = Eigen::MatrixXd::Zero(dof, row_cap);
      jac_link = Eigen::MatrixXd::Zero(3, dof);
      jac_other = Eigen::MatrixXd::Zero(3, dof);
      g_chol = Eigen::MatrixXd::Zero(dof + row_cap, dof + row_cap);
      g_rhs = Eigen::VectorXd::Zero(dof + row_cap);
    }
    set_obstacles(options.contact.obstacles);
    joint_taken = Eigen::VectorXi::Zero(dof);
    free_rows.reserve(static_cast<std::size_t>(dof));
    rows.reserve(3 * static_cast<std::size_t>(dof));
    truth = sized(dof);
    measured = sized(dof);
    delay_ring.assign(options.sensors.delay_steps + 1, sized(dof));
  }

  bool set_obstacles(const std::vector<ContactObstacle>& list) {
    if (same_obstacles(list, obstacles)) return false;  // allocates nothing
    if (list.size() > static_cast<std::size_t>(kMaxContactObstacles)) {
      throw PlantError(fmt::format("{} obstacles: the plant's world holds at most {}", list.size(),
                                   kMaxContactObstacles));
    }
    for (const ContactObstacle& o : list) {
      const Eigen::Vector3d& d = o.shape.size;
      bool positive = d.x() > 0.0;
      if (o.shape.kind == model::Shape::Kind::kBox)
        positive = positive && d.y() > 0.0 && d.z() > 0.0;
      if (o.shape.kind == model::Shape::Kind::kCylinder) positive = positive && d.y() > 0.0;
      if (!d.allFinite() || !positive || !o.shape.origin.matrix().allFinite()) {
        throw PlantError(fmt::format(
            "obstacle {} '{}': sizes must be finite and > 0 and the pose finite", o.id, o.name));
      }
    }
    obstacles = list;
    if (contact_world) contact_world->set_obstacles(obstacles);
    return true;
  }

  [[nodiscard]] std::vector<std::string> excluded_contact_pairs() const {
    if (!contact_world) return {};
    return contact_world->excluded_pairs();
  }

  void check(const Eigen::VectorXd& v, const char* what) const {
    if (v.size() != n()) {
      throw PlantError(fmt::format("{} has {} entries; robot '{}' has {} joints", what, v.size(),
                                   robot.model.name, n()));
    }
    if (!v.allFinite()) throw PlantError(fmt::format("{} has a non-finite entry", what));
  }

  void set_state(const Eigen::VectorXd& q, const Eigen::VectorXd& qd) {
    check(q, "q");
    check(qd, "qd");
    for (int i = 0; i < n(); ++i) arm->set_joint(i, q[i], qd[i]);
    rotor_q = q;
    rotor_qd = qd;
    current.setZero();
    friction_impulse.setZero();
    lower_impulse.setZero();
    upper_impulse.setZero();
    tau_applied.setZero();
    transmitted.setZero();
    voltage.setConstant(options.motors ? 0.0 : kNaN);
    flags.setZero();
    contacts.clear();
    contact_active = false;
    update_truth();
    ring_count = 0;
    sense();
  }

  [[nodiscard]] double max_payload_mass() const {
    double total = 0.0;
    for (const model::Body& b : base_model.bodies) total += b.inertial.mass;
    return 10.0 * total;
  }

  void set_payload(double mass, const Eigen::Vector3d& com) {
    if (!std::isfinite(mass) || mass < 0.0 || mass > max_payload_mass()) {
      throw PlantError(
          fmt::format("payload mass {} kg is not in [0, {}] kg (10 times the arm's total mass)",
                      mass, max_payload_mass()));
    }
    if (!com.allFinite() || com.norm() > kMaxPayloadOffset) {
      throw PlantError(
          fmt::format("payload com ({}, {}, {}) m is not finite or farther than {} m "
                      "from the last body's origin",
                      com.x(), com.y(), com.z(), kMaxPayloadOffset));
    }
    model::Model changed = model::with_point_mass(base_model, n() - 1, mass, com);
    // Bullet fixes each link's COM offset and principal axes at setup: rebuild, keep (q, q').
    auto rebuilt = std::make_unique<detail::BulletArm>(changed, gravity);
    for (int i = 0; i < n(); ++i) rebuilt->set_joint(i, arm->q(i), arm->qd(i));
    arm = std::move(rebuilt);
    robot.model = std::move(changed);
    payload.mass = mass;
    payload.com = com;
  }

  double friction_bound(const Joint& j, double v) const {
    const double coulomb = v >= 0.0 ? j.f.coulomb_positive : j.f.coulomb_negative;
    const double stiction = std::max(j.f.stiction, coulomb);
    const double vs = j.f.stribeck_velocity > 0.0 ? j.f.stribeck_velocity : 1e-3;
    return coulomb + (stiction - coulomb) * std::exp(-(v / vs) * (v / vs)) +
           j.f.viscous * std::abs(v);
  }

  const Measurement& step(const Input& input) {
    check(input.value, "command");
    if (input.mode != InputMode::kTorque && input.mode != InputMode::kVoltage) {
      throw PlantError("unknown input mode");
    }
    if (input.mode == InputMode::kVoltage && !options.motors) {
      throw PlantError("voltage commands need the motor layer (plant.motors is false)");
    }
    const double h = options.dt / substeps;
    tau_applied.setZero();
    voltage.setConstant(options.motors ? 0.0 : kNaN);
    flags.setZero();
    for (int s = 0; s < substeps; ++s) substep(input, h);
    ++steps;
    update_truth();
    sense();
    return measured;
  }

  void substep(const Input& input, double h) {
    const int dof = n();
    for (int i = 0; i < dof; ++i) {
      const Joint& j = joints[i];
      q_start[i] = arm->q(i);
      v_start[i] = arm->qd(i);
      const double u_i = input.value[i];
      if (!j.motor) {
        double tau = u_i;
        if (std::abs(tau) > j.tau_max) {
          tau = std::copysign(j.tau_max, tau);
          flags[i] |= joint_flag::kTorqueSaturated;
        }
        tau_link[i] = tau;
        tau_applied[i] = tau;
      } else {
        tau_applied[i] = j.gear * motor_torque(i, j, input.mode, u_i, voltage[i], flags[i]);
        tau_link[i] = 0.0;  // the link is driven through the transmission row
        w_free[i] = rotor_qd[i] + h * tau_applied[i] / j.rotor;
      }
    }
    // Bullet's tree: M(q) and bias(q, q') at the step's start. The links' free motion and the
    // transmission rows with the links eliminated, from one factor of K = M + (E + R)^-1 (see
    // the file comment): v_row = v + K^-1 ((E + R)^-1 b0 + h (tau_link - bias)).
    arm->dynamics(k_chol, bias);
    for (int i = 0; i < dof; ++i) {
      const Joint& j = joints[i];
      k_chol(i, i) += j.coupled_inertia;  // 0 without a motor
      rhs[i] = 0.0;
      if (j.motor) {
        rhs[i] = w_free[i] - v_start[i];
        if (j.flexible) {
          rhs[i] += j.deflection_gain * (rotor_q[i] - q_start[i]) + (rotor_qd[i] - v_start[i]);
        }
      }
      v_row[i] = j.coupled_inertia * rhs[i] + h * (tau_link[i] - bias[i]);
    }
    cholesky(k_chol, dof);
    cholesky_solve(k_chol, dof, v_row);
    if (options.integrator == Integrator::kRk4) {
      rk4_stages(h);  // v_row and the position increment dq from four stages
    } else {
      v_row += v_start;
    }

    impulse.setZero();
    stop_active.setZero();
    rows.clear();
    for (int i = 0; i < dof; ++i) {
      Joint& j = joints[i];
      if (j.friction) {
        const double bound = h * friction_bound(j, v_start[i]);
        rows.push_back(Row{i, 0.0, -bound, bound, &friction_impulse[i], false});
      } else {
        friction_impulse[i] = 0.0;
      }
    }
    setup_contacts(h);  // the contact rows at the step's start (none with contact off)
    // Stops join where the step would end at or past a limit; after a solve, a joint that the
    // friction impulses pushed towards a limit may join too (at most once per joint).
    u = v_row;
    bool w_ready = false;
    for (int pass = 0; pass <= dof; ++pass) {
      if (!add_stop_rows(h) && pass > 0) break;
      if (rows.empty() && contact_rows.empty()) break;
      if (!w_ready) {
        w_ready = true;
        cholesky_inverse(k_chol, dof, y_mat, w_mat);  // W = K^-1
        prepare_contact_rows();
      }
      solve_rows();
    }
    for (int i = 0; i < dof; ++i) {
      if (!stop_active[i]) lower_impulse[i] = upper_impulse[i] = 0.0;
    }
    finish_contacts(h);
    // u now holds the final link velocities (v_row without rows, the solve's result with them);
    // Bullet's position half-step follows.
    if (options.integrator == Integrator::kRk4) {
      rk4_positions(h);
    } else {
      for (int i = 0; i < dof; ++i) u[i] = arm->set_velocity(i, u[i]);  // Bullet's velocity cap
      arm->advance_positions(h);
    }
    for (int i = 0; i < dof; ++i) {
      const Joint& j = joints[i];
      if (!j.motor) continue;
      const double q_new = arm->q(i);
      // The transmission impulse from its own row, (E + R + A) p + A f = b, with A (p + f) =
      // u - v_free the links' velocity change: per joint, (E + R) p = b - (u - v_free) =
      // b0 - (u - v), v_free cancelling (b0 = b + v_free - v, see the file comment).
      p[i] = j.coupled_inertia * (rhs[i] - (u[i] - v_start[i]));
      transmitted[i] = p[i] / h;
      if (j.flexible) {
        const double w_new = w_free[i] - p[i] / j.rotor;
        const double d = rotor_q[i] - q_start[i];
        const double dd = rotor_qd[i] - v_start[i];
        const double dd_new = w_new - u[i];
        rotor_q[i] = q_new + d + 0.5 * h * (dd + dd_new);
        rotor_qd[i] = w_new;
      } else {
        rotor_q[i] = q_new;  // the gear row holds w = q' exactly; no drift to correct
        rotor_qd[i] = u[i];
      }
    }
  }

  // Fourth-order Runge-Kutta-Nystrom on K(q) q'' = tau_link + g - bias(q, q') over the step (g:
  // the transmission rows' held torque, see the file comment), in the form for q'' = f(q, q')
  // whose two middle stages share one position (E. J. Nystrom, Acta Soc. Sci. Fennicae 50(13),
  // 1925; E. Kreyszig, "Advanced Engineering Mathematics", 10th ed., Wiley 2011, sec. 21.3):
  //   A1 = f(q, v)                      (the step's own factor: on entry v_row = h A1)
  //   Q2 = q + h/2 v + h^2/8 A1,  A2 = f(Q2, v + h/2 A1)
  //                               A3 = f(Q2, v + h/2 A2)   (K(Q2)'s factor again: bias only)
  //   Q4 = q + h v + h^2/2 A3,    A4 = f(Q4, v + h A3)
  //   v+ = v + h/6 (A1 + 2 A2 + 2 A3 + A4),  q+ = q + h v + h^2/6 (A1 + A2 + A3)
  // (q+ is classical RK4's position formula; the middle stages' common position saves one M(q)
  // and one factorisation of the three that classical RK4 adds). Leaves v_row = v+ and
  // dq = q+ - q.
  void rk4_stages(double h) {
    const int dof = n();
    const double h2 = 0.5 * h, h8 = h * h / 8.0, hh2 = 0.5 * h * h;
    // Stage 2's state from A1 (= v_row / h); v_sum = A1 + 2 A2 + 2 A3 + A4 and dq = A1 + A2 + A3
    // are summed as the stages come. Plain loops: each is one pass over n entries.
    for (int i = 0; i < dof; ++i) {
      const double a1 = v_row[i] / h;
      held[i] = joints[i].coupled_inertia * rhs[i] / h + tau_link[i];
      v_sum[i] = a1;
      dq[i] = a1;
      stage_q[i] = q_start[i] + h2 * v_start[i] + h8 * a1;
      stage_v[i] = v_start[i] + h2 * a1;
    }
    // Stage 2: K(Q2) and its factor, A2.
    arm->dynamics_at(stage_q, stage_v, stage_mass, stage_bias);
    for (int i = 0; i < dof; ++i) {
      stage_mass(i, i) += joints[i].coupled_inertia;
      stage_a[i] = held[i] - stage_bias[i];
    }
    cholesky(stage_mass, dof);
    cholesky_solve(stage_mass, dof, stage_a);  // A2
    for (int i = 0; i < dof; ++i) {
      v_sum[i] += 2.0 * stage_a[i];
      dq[i] += stage_a[i];
      stage_v[i] = v_start[i] + h2 * stage_a[i];
    }
    // Stage 3, at stage 2's position: the bias only, on K(Q2)'s factor.
    arm->bias_at(stage_q, stage_v, stage_bias);
    for (int i = 0; i < dof; ++i) stage_a[i] = held[i] - stage_bias[i];
    cholesky_solve(stage_mass, dof, stage_a);  // A3
    for (int i = 0; i < dof; ++i) {
      v_sum[i] += 2.0 * stage_a[i];
      dq[i] += stage_a[i];
      stage_q[i] = q_start[i] + h * v_start[i] + hh2 * stage_a[i];
      stage_v[i] = v_start[i] + h * stage_a[i];
    }
    // Stage 4.
    arm->dynamics_at(stage_q, stage_v, stage_mass, stage_bias);
    for (int i = 0; i < dof; ++i) {
      stage_mass(i, i) += joints[i].coupled_inertia;
      stage_a[i] = held[i] - stage_bias[i];
    }
    cholesky(stage_mass, dof);
    cholesky_solve(stage_mass, dof, stage_a);  // A4
    const double h6 = h / 6.0, hh6 = h * h / 6.0;
    for (int i = 0; i < dof; ++i) {
      v_row[i] = v_start[i] + h6 * (v_sum[i] + stage_a[i]);
      dq[i] = h * v_start[i] + hh6 * dq[i];
    }
  }

  // RK4's positions q + dq, moved by h times what the rows changed the velocities (their
  // impulses act at the step's start); a joint with a stop row or stuck by friction this step
  // takes q + h u instead (the semi-implicit position step), so that it ends within its limit
  // (the stop row bounds q + h u) or exactly where it stood.
  void rk4_positions(double h) {
    const int dof = n();
    stuck.setZero();
    for (const Row& r : rows) {
      if (!r.stop && *r.impulse > r.lo && *r.impulse < r.hi) stuck[r.joint] = 1;
    }
    const double cap = arm->max_velocity();
    for (int i = 0; i < dof; ++i) {
      const double ui = std::clamp(u[i], -cap, cap);
      const bool held_here = stop_active[i] != 0 || stuck[i] != 0 || contact_active;
      const double q_new =
          held_here ? q_start[i] + h * ui : q_start[i] + dq[i] + h * (ui - v_row[i]);
      u[i] = ui;
      arm->set_joint(i, q_new, ui);
    }
  }

  // Adds a stop row for every joint with a limit that the current speeds u would carry to within
  // kStopMargin of it, or past it; returns whether it added any.
  bool add_stop_rows(double h) {
    bool added = false;
    for (int i = 0; i < n(); ++i) {
      const Joint& j = joints[i];
      if (stop_active[i]) continue;
      const double q = q_start[i];
      // Where the step would end: q + h u, and under RK4 its own position (q + dq moved by the
      // rows' velocity change), so that a joint RK4 would carry past a limit gets its row.
      double low = q + h * u[i];
      double high = low;
      if (options.integrator == Integrator::kRk4) {
        const double rk4_end = q + dq[i] + h * (u[i] - v_row[i]);
        low = std::min(low, rk4_end);
        high = std::max(high, rk4_end);
      }
      if (low <= j.lower + kStopMargin) {
        const double gap = q - j.lower;  // < 0: past the limit
        const double v_min = (gap >= 0.0 ? -gap : -kStopRecovery * gap) / h;
        lower_impulse[i] = std::max(lower_impulse[i], 0.0);
        rows.push_back(Row{i, v_min, 0.0, kInf, &lower_impulse[i], true});
        stop_active[i] = 1;
        added = true;
      } else if (high >= j.upper - kStopMargin) {
        const double gap = j.upper - q;
        const double v_max = (gap >= 0.0 ? gap : kStopRecovery * gap) / h;
        upper_impulse[i] = std::min(upper_impulse[i], 0.0);
        rows.push_back(Row{i, v_max, -kInf, 0.0, &upper_impulse[i], true});
        stop_active[i] = 1;
        added = true;
      }
    }
    return added;
  }

  // The rows' box LCP: u = v_row + W impulse, each row's impulse in [lo, hi], and u at the row's
  // target where the impulse is inside its bounds (above it at hi, below it at lo).
  // Projected Gauss-Seidel sweeps (rows in order, friction first, stops last), then the rows
  // strictly inside their bounds are re-solved exactly with the others held: PGS alone converges
  // slowly on a coupled arm (W is far from diagonal) and would let a stuck joint creep.
  void solve_rows() {
    impulse.setZero();
    for (Row& r : rows) {
      *r.impulse = std::clamp(*r.impulse, r.lo, r.hi);  // warm start within today's bounds
      impulse[r.joint] += *r.impulse;
    }
    u = v_row;
    u.noalias() += w_mat * impulse;
    for (std::size_t k = 0; k < contact_rows.size(); ++k) {  // within their bounds as they stand
      ContactRow& r = contact_rows[k];
      contact_bounds(r);
      const double start = std::clamp(r.impulse, r.lo, r.hi);
      r.impulse = 0.0;
      if (start != 0.0) move_contact(k, start);
    }
    sweep_rows(options.solver_iterations);
    for (int round = 0; round < kPolishRounds; ++round) {
      if (polish_rows() && complementary()) break;
      sweep_rows(2);
    }
  }

  void sweep_rows(int sweeps) {
    for (int sweep = 0; sweep < sweeps; ++sweep) {
      double largest = 0.0;
      for (Row& r : rows) {
        const double wjj = w_mat(r.joint, r.joint);
        const double next = std::clamp(*r.impulse + (r.target - u[r.joint]) / wjj, r.lo, r.hi);
        const double delta = next - *r.impulse;
        if (delta == 0.0) continue;
        move(r, delta);
        largest = std::max(largest, std::abs(delta) * wjj);
      }
      for (std::size_t k = 0; k < contact_rows.size(); ++k) {
        ContactRow& r = contact_rows[k];
        if (r.mass == 0.0) continue;
        contact_bounds(r);
        const double next =
            std::clamp(r.impulse + (r.target - contact_speed(k)) / r.mass, r.lo, r.hi);
        const double delta = next - r.impulse;
        if (delta == 0.0) continue;
        move_contact(k, delta);
        largest = std::max(largest, std::abs(delta) * r.mass);
      }
      if (largest <= kSolverTolerance) break;
    }
  }

  void move(Row& r, double delta) {
    *r.impulse += delta;
    impulse[r.joint] += delta;
    u += w_mat.col(r.joint) * delta;
  }

  // ---- contact rows ----

  // The step's contact points at its start (q_start) and their rows: per point a normal row
  // J_n u >= target (impulse >= 0), with friction two tangent rows J_t u = 0 within +-mu times
  // the normal impulse. J = n^T (J_link - J_other) with the points' position Jacobians from the
  // model library's kinematics (J_other = 0 for an obstacle or the base). The normal row's
  // target: -phi / h for a gap phi >= 0 (the step may close the gap, not pass it: Stewart and
  // Trinkle's linearised non-penetration, a speculative contact), recovery * (overlap - slop) / h
  // for an overlap beyond the slop (Baumgarte stabilisation), 0 in between.
  void setup_contacts(double h) {
    contact_rows.clear();
    contact_points.clear();
    contact_frames.clear();
    contact_first_row.clear();
    contacts.clear();
    contact_active = false;
    if (!contact_world || contact_world->empty()) return;
    const std::vector<detail::ContactPoint>& found = contact_world->detect(robot.model, q_start);
    const model::Data& data = contact_world->data();
    const ContactOptions& c = options.contact;
    const bool friction = c.friction > 0.0;
    const int dof = n();
    for (const detail::ContactPoint& pt : found) {
      const Eigen::Vector3d& nrm = pt.normal;
      const Eigen::Vector3d axis =
          std::abs(nrm.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
      const Eigen::Vector3d t1 = nrm.cross(axis).normalized();
      const Eigen::Vector3d t2 = nrm.cross(t1);
      const Eigen::Vector3d on_link =
          data.world_T_body[static_cast<std::size_t>(pt.link)].inverse() * pt.on_link;
      model::point_jacobian(robot.model, data, pt.link, on_link, jac_link);
      if (pt.other_link >= 0) {
        const Eigen::Vector3d on_other =
            data.world_T_body[static_cast<std::size_t>(pt.other_link)].inverse() * pt.on_other;
        model::point_jacobian(robot.model, data, pt.other_link, on_other, jac_other);
        jac_link -= jac_other;
      }
      // A grazing contact, whose normal no joint moves the point along (a planar arm beside an
      // obstacle's face parallel to its plane): no row (see kGrazing).
      double normal_rate = 0.0;
      for (int i = 0; i < dof; ++i) normal_rate += std::pow(jac_link.col(i).dot(nrm), 2);
      if (normal_rate <= kGrazing * kGrazing * jac_link.squaredNorm()) continue;
      const int first = static_cast<int>(contact_rows.size());
      Eigen::Matrix3d frame;
      frame.col(0) = nrm;
      frame.col(1) = t1;
      frame.col(2) = t2;
      const double phi = pt.distance;
      ContactRow normal;
      normal.target = phi >= 0.0 ? -phi / h : c.recovery * std::max(0.0, -phi - c.slop) / h;
      normal.lo = 0.0;
      normal.hi = kInf;
      const int count = friction ? 3 : 1;
      for (int k = 0; k < count; ++k) {
        const Eigen::Index col = first + k;
        for (int i = 0; i < dof; ++i) contact_jt(i, col) = jac_link.col(i).dot(frame.col(k));
        ContactRow row = normal;
        if (k > 0) {
          row = ContactRow{};
          row.normal = first;
        }
        contact_rows.push_back(row);
      }
      contact_points.push_back(pt);
      contact_frames.push_back(frame);
      contact_first_row.push_back(first);
    }
  }

  // W J^T and J W J^T of every contact row, once W = K^-1 is formed.
  void prepare_contact_rows() {
    const int dof = n();
    for (std::size_t r = 0; r < contact_rows.size(); ++r) {
      const auto c = static_cast<Eigen::Index>(r);
      double mass = 0.0;
      for (int i = 0; i < dof; ++i) {
        double v = 0.0;
        for (int k = 0; k < dof; ++k) v += w_mat(i, k) * contact_jt(k, c);
        contact_wj(i, c) = v;
        mass += contact_jt(i, c) * v;
      }
      contact_rows[r].mass = mass > kContactMassFloor ? mass : 0.0;
    }
  }

  // A friction row's bounds from its normal row's impulse as it stands.
  void contact_bounds(ContactRow& r) const {
    if (r.normal < 0) return;
    const double bound =
        options.contact.friction * contact_rows[static_cast<std::size_t>(r.normal)].impulse;
    r.lo = -bound;
    r.hi = bound;
  }

  [[nodiscard]] double contact_speed(std::size_t k) const {
    const auto c = static_cast<Eigen::Index>(k);
    double v = 0.0;
    for (int i = 0; i < n(); ++i) v += contact_jt(i, c) * u[i];
    return v;
  }

  void move_contact(std::size_t k, double delta) {
    contact_rows[k].impulse += delta;
    const auto c = static_cast<Eigen::Index>(k);
    for (int i = 0; i < n(); ++i) u[i] += contact_wj(i, c) * delta;
  }

  // After the solve: whether a contact row carried an impulse (then an RK4 step takes the
  // semi-implicit positions, which the rows bound), and the reported contacts: every point that
  // carried a normal impulse or whose shapes overlapped, its force on the link the impulse / h.
  void finish_contacts(double h) {
    const bool friction = options.contact.friction > 0.0;
    for (std::size_t c = 0; c < contact_points.size(); ++c) {
      const detail::ContactPoint& pt = contact_points[c];
      const auto first = static_cast<std::size_t>(contact_first_row[c]);
      const double ln = contact_rows[first].impulse;
      const double lt1 = friction ? contact_rows[first + 1].impulse : 0.0;
      const double lt2 = friction ? contact_rows[first + 2].impulse : 0.0;
      if (ln != 0.0 || lt1 != 0.0 || lt2 != 0.0) contact_active = true;
      if (!(ln > 0.0) && !(pt.distance < 0.0)) continue;
      const Eigen::Matrix3d& frame = contact_frames[c];
      Contact out;
      out.link = pt.link;
      if (pt.obstacle >= 0) {
        out.other = Contact::Other::kObstacle;
        out.other_index = obstacles[static_cast<std::size_t>(pt.obstacle)].id;
      } else if (pt.other_link >= 0) {
        out.other = Contact::Other::kLink;
        out.other_index = pt.other_link;
      } else {
        out.other = Contact::Other::kBase;
        out.other_index = -1;
      }
      out.position = pt.on_link;
      out.normal = frame.col(0);
      out.depth = std::max(0.0, -pt.distance);
      out.normal_force = ln / h;
      out.force = (ln * frame.col(0) + lt1 * frame.col(1) + lt2 * frame.col(2)) / h;
      contacts.push_back(out);
    }
  }

  // One exact step on the rows strictly inside their bounds (at most one per joint, a stop
  // before the joint's friction row): W_FF delta = target_F - u_F, taken as far as the bounds
  // allow (a principal-pivoting step on the LCP; K. G. Murty, "Linear Complementarity, Linear
  // and Nonlinear Programming", Heldermann 1988, ch. 4). Returns whether the whole step fitted.
  bool polish_rows() {
    free_rows.clear();
    joint_taken.setZero();
    for (const bool stops : {true, false}) {
      for (int k = 0; k < static_cast<int>(rows.size()); ++k) {
        const Row& r = rows[static_cast<std::size_t>(k)];
        if (r.stop != stops || joint_taken[r.joint]) continue;
        if (*r.impulse > r.lo && *r.impulse < r.hi) {
          free_rows.push_back(k);
          joint_taken[r.joint] = 1;
        }
      }
    }
    free_contact_rows.clear();
    for (std::size_t k = 0; k < contact_rows.size(); ++k) {
      ContactRow& r = contact_rows[k];
      contact_bounds(r);
      if (r.mass > 0.0 && r.impulse > r.lo && r.impulse < r.hi) {
        free_contact_rows.push_back(static_cast<int>(k));
      }
    }
    const auto mj = static_cast<Eigen::Index>(free_rows.size());
    const auto m = mj + static_cast<Eigen::Index>(free_contact_rows.size());
    if (m == 0) return true;
    for (Eigen::Index a = 0; a < mj; ++a) {
      const Row& ra = rows[static_cast<std::size_t>(free_rows[static_cast<std::size_t>(a)])];
      g_rhs[a] = ra.target - u[ra.joint];
      for (Eigen::Index b = 0; b <= a; ++b) {
        const Row& rb = rows[static_cast<std::size_t>(free_rows[static_cast<std::size_t>(b)])];
        g_chol(a, b) = w_mat(ra.joint, rb.joint);
      }
    }
    // Contact rows after the joint rows: W's entries become J_a W e_j = (W J_a^T)_j and
    // J_a W J_b^T.
    for (Eigen::Index a = mj; a < m; ++a) {
      const auto ka = static_cast<std::size_t>(free_contact_rows[static_cast<std::size_t>(a - mj)]);
      const auto ca = static_cast<Eigen::Index>(ka);
      g_rhs[a] = contact_rows[ka].target - contact_speed(ka);
      for (Eigen::Index b = 0; b < mj; ++b) {
        const Row& rb = rows[static_cast<std::size_t>(free_rows[static_cast<std::size_t>(b)])];
        g_chol(a, b) = contact_wj(rb.joint, ca);
      }
      for (Eigen::Index b = mj; b <= a; ++b) {
        const auto cb =
            static_cast<Eigen::Index>(free_contact_rows[static_cast<std::size_t>(b - mj)]);
        double v = 0.0;
        for (int i = 0; i < n(); ++i) v += contact_jt(i, ca) * contact_wj(i, cb);
        g_chol(a, b) = v;
      }
      g_chol(a, a) *= 1.0 + kContactRegularization;
    }
    if (m == mj) {
      cholesky(g_chol, m);
    } else if (!cholesky_checked(g_chol, m)) {
      return false;  // leave the rows to the sweeps
    }
    cholesky_solve(g_chol, m, g_rhs);
    double t = 1.0;
    for (Eigen::Index a = 0; a < mj; ++a) {
      const Row& r = rows[static_cast<std::size_t>(free_rows[static_cast<std::size_t>(a)])];
      const double next = *r.impulse + g_rhs[a];
      if (next > r.hi) t = std::min(t, (r.hi - *r.impulse) / g_rhs[a]);
      if (next < r.lo) t = std::min(t, (r.lo - *r.impulse) / g_rhs[a]);
    }
    for (Eigen::Index a = mj; a < m; ++a) {
      const ContactRow& r = contact_rows[static_cast<std::size_t>(
          free_contact_rows[static_cast<std::size_t>(a - mj)])];
      const double next = r.impulse + g_rhs[a];
      if (next > r.hi) t = std::min(t, (r.hi - r.impulse) / g_rhs[a]);
      if (next < r.lo) t = std::min(t, (r.lo - r.impulse) / g_rhs[a]);
    }
    for (Eigen::Index a = 0; a < mj; ++a) {
      Row& r = rows[static_cast<std::size_t>(free_rows[static_cast<std::size_t>(a)])];
      const double next = std::clamp(*r.impulse + t * g_rhs[a], r.lo, r.hi);
      move(r, next - *r.impulse);
    }
    for (Eigen::Index a = mj; a < m; ++a) {
      const auto k = static_cast<std::size_t>(free_contact_rows[static_cast<std::size_t>(a - mj)]);
      ContactRow& r = contact_rows[k];
      const double next = std::clamp(r.impulse + t * g_rhs[a], r.lo, r.hi);
      move_contact(k, next - r.impulse);
    }
    return t == 1.0;
  }

  // Whether every row at a bound pushes the right way (u on the side of its target that the
  // bound stops it from reaching).
  [[nodiscard]] bool complementary() const {
    for (const Row& r : rows) {
      const double gap = r.target - u[r.joint];
      if (*r.impulse >= r.hi && gap < -kSolverTolerance) return false;
      if (*r.impulse <= r.lo && gap > kSolverTolerance) return false;
    }
    for (std::size_t k = 0; k < contact_rows.size(); ++k) {
      const ContactRow& r = contact_rows[k];
      if (r.mass == 0.0) continue;
      double lo = r.lo, hi = r.hi;
      if (r.normal >= 0) {
        hi = options.contact.friction * contact_rows[static_cast<std::size_t>(r.normal)].impulse;
        lo = -hi;
      }
      const double gap = r.target - contact_speed(k);
      if (r.impulse >= hi && gap < -kSolverTolerance) return false;
      if (r.impulse <= lo && gap > kSolverTolerance) return false;
    }
    return true;
  }

  // Motor-side torque K_tau i after the electrical model and the limits; writes the voltage
  // the amplifier applied and the saturation flags.
  double motor_torque(int i, const Joint& j, InputMode mode, double command, double& voltage_out,
                      int& flags_out) {
    const double w = j.gear * rotor_qd[i];  // [rad/s] motor side
    const double back_emf = j.m.back_emf_constant * w;
    double v = 0.0;
    if (mode == InputMode::kTorque) {
      double tau = command;
      if (std::abs(tau) > j.tau_max) {
        tau = std::copysign(j.tau_max, tau);
        flags_out |= joint_flag::kTorqueSaturated;
      }
      double i_cmd = tau / (j.gear * j.m.torque_constant);
      if (std::abs(i_cmd) > j.i_max) {
        i_cmd = std::copysign(j.i_max, i_cmd);
        flags_out |= joint_flag::kCurrentSaturated;
      }
      v = j.m.armature_resistance * i_cmd + back_emf;  // what an ideal current amplifier applies
      if (std::abs(v) <= j.v_max) {
        voltage_out = v;
        current[i] = i_cmd;
        return j.m.torque_constant * i_cmd;
      }
      v = std::copysign(j.v_max, v);  // amplifier out of voltage: the current falls short
      flags_out |= joint_flag::kVoltageSaturated;
    } else {
      v = command;
      if (std::abs(v) > j.v_max) {
        v = std::copysign(j.v_max, v);
        flags_out |= joint_flag::kVoltageSaturated;
      }
    }
    const double i_ss = (v - back_emf) / j.m.armature_resistance;
    double i_new = i_ss;
    if (j.inductance) {
      i_new = i_ss + (current[i] - i_ss) * j.decay;
    }
    if (std::abs(i_new) > j.i_max) {
      i_new = std::copysign(j.i_max, i_new);
      flags_out |= joint_flag::kCurrentSaturated;
    }
    current[i] = i_new;
    voltage_out = v;
    return j.m.torque_constant * i_new;
  }

  [[nodiscard]] double spring_torque(int i, const Joint& j) const {
    return j.t.stiffness * (rotor_q[i] - arm->q(i)) + j.t.damping * (rotor_qd[i] - arm->qd(i));
  }

  void update_truth() {
    for (int i = 0; i < n(); ++i) {
      const Joint& j = joints[i];
      truth.q[i] = arm->q(i);
      truth.qd[i] = arm->qd(i);
      truth.motor_q[i] = j.motor ? j.gear * rotor_q[i] : kNaN;
      truth.motor_qd[i] = j.motor ? j.gear * rotor_qd[i] : kNaN;
      truth.current[i] = j.motor ? current[i] : kNaN;
      if (!j.motor) {
        truth.tau_measured[i] = tau_applied[i];
      } else if (j.flexible) {
        truth.tau_measured[i] = spring_torque(i, j);
      } else {
        truth.tau_measured[i] = transmitted[i];
      }
      int f = flags[i];
      if (truth.q[i] <= j.lower || lower_impulse[i] > 0.0) f |= joint_flag::kAtLowerLimit;
      if (truth.q[i] >= j.upper || upper_impulse[i] < 0.0) f |= joint_flag::kAtUpperLimit;
      if (std::abs(truth.qd[i]) > robot.model.bodies[i].joint.velocity_limit) {
        f |= joint_flag::kVelocityLimit;
      }
      truth.joint_flags[i] = f;
    }
    truth.tau_applied = tau_applied;
    truth.voltage_applied = voltage;
  }

  static double quantize(double x, double counts) {
    if (!(counts > 0.0) || !std::isfinite(x)) return x;
    const double res = 2.0 * std::numbers::pi / counts;
    return std::round(x / res) * res;
  }

  // The delay line is a ring of the last delay_steps + 1 true states; until it is full (after
  // set_state) the oldest state it holds is measured.
  void sense() {
    const SensorOptions& s = options.sensors;
    const int size = static_cast<int>(delay_ring.size());
    if (size == 1) {
      measured = truth;
    } else {
      ring_newest = ring_count == 0 ? 0 : (ring_newest + 1) % size;
      ring_count = std::min(ring_count + 1, size);
      delay_ring[static_cast<std::size_t>(ring_newest)] = truth;
      const int oldest = (ring_newest - ring_count + 1 + size) % size;
      measured = delay_ring[static_cast<std::size_t>(oldest)];
    }
    std::normal_distribution<double> normal(0.0, 1.0);
    for (int i = 0; i < n(); ++i) {
      measured.q[i] = quantize(measured.q[i], s.joint_encoder_counts);
      measured.motor_q[i] = quantize(measured.motor_q[i], s.motor_encoder_counts);
      if (s.q_noise > 0.0) measured.q[i] += s.q_noise * normal(rng);
      if (s.qd_noise > 0.0) measured.qd[i] += s.qd_noise * normal(rng);
      if (s.tau_noise > 0.0) measured.tau_measured[i] += s.tau_noise * normal(rng);
    }
  }

  [[nodiscard]] double energy() const {
    double e = arm->kinetic_energy() + arm->potential_energy();
    for (int i = 0; i < n(); ++i) {
      const Joint& j = joints[i];
      if (j.motor) e += 0.5 * j.rotor * rotor_qd[i] * rotor_qd[i];
      if (j.flexible) {
        const double d = rotor_q[i] - arm->q(i);
        e += 0.5 * j.t.stiffness * d * d;
      }
    }
    return e;
  }
};

Plant::Plant(const model::RobotDescription& robot, const PlantOptions& options)
    : impl_(std::make_unique<Impl>(robot, options)) {
  if (static_cast<int>(robot.actuators.size()) != robot.model.dof()) {
    throw PlantError(fmt::format("robot '{}' has {} actuator entries for {} joints",
                                 robot.model.name, robot.actuators.size(), robot.model.dof()));
  }
  impl_->build();
  Eigen::VectorXd q0(dof());
  for (int i = 0; i < dof(); ++i) {
    const model::Joint& j = robot.model.bodies[i].joint;
    q0[i] = std::clamp(0.0, j.lower, j.upper);
  }
  impl_->set_state(q0, Eigen::VectorXd::Zero(dof()));
}

Plant::~Plant() = default;

int Plant::dof() const { return impl_->n(); }
double Plant::dt() const { return impl_->options.dt; }
int Plant::substeps() const { return impl_->substeps; }
double Plant::time() const { return static_cast<double>(impl_->steps) * impl_->options.dt; }
std::int64_t Plant::step_count() const { return impl_->steps; }
const model::Model& Plant::model() const { return impl_->robot.model; }
const model::Model& Plant::base_model() const { return impl_->base_model; }
void Plant::set_payload(double mass, const Eigen::Vector3d& com) { impl_->set_payload(mass, com); }
const Payload& Plant::payload() const { return impl_->payload; }
double Plant::max_payload_mass() const { return impl_->max_payload_mass(); }
const PlantOptions& Plant::options() const { return impl_->options; }
void Plant::set_state(const Eigen::VectorXd& q, const Eigen::VectorXd& qd) {
  impl_->set_state(q, qd);
}
const Measurement& Plant::step(const Input& input) { return impl_->step(input); }
const Measurement& Plant::measurement() const { return impl_->measured; }
const Measurement& Plant::truth() const { return impl_->truth; }
double Plant::mechanical_energy() const { return impl_->energy(); }
bool same_obstacles(const std::vector<ContactObstacle>& a, const std::vector<ContactObstacle>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const ContactObstacle& x = a[i];
    const ContactObstacle& y = b[i];
    if (x.id != y.id || x.name != y.name || x.shape.kind != y.shape.kind ||
        x.shape.size != y.shape.size || x.shape.origin.matrix() != y.shape.origin.matrix()) {
      return false;
    }
  }
  return true;
}

bool Plant::set_obstacles(const std::vector<ContactObstacle>& obstacles) {
  return impl_->set_obstacles(obstacles);
}
const std::vector<ContactObstacle>& Plant::obstacles() const { return impl_->obstacles; }
const std::vector<Contact>& Plant::contacts() const { return impl_->contacts; }
std::vector<std::string> Plant::excluded_contact_pairs() const {
  return impl_->excluded_contact_pairs();
}

}  // namespace arm::plant
