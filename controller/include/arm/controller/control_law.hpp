// One small control-law interface for every law of Koditschek (1987).
//
// After libfranka (the whole control contract is one callback from state to command),
// ros2_control (a lifecycle: configure, then activate, then compute each cycle) and OMPL (named,
// ranged parameters, one conformance suite over every implementation):
//
//   auto law = arm::controller::default_registry().create("pd_gravity");
//   ConfigureResult r = law->configure(context, {{"kp", {50.0}}, {"kd", {10.0}}});
//   if (!r.ok) ...  r.reason names the parameter and why
//   law->activate(state, reference);                 // bumpless: initialise from the state
//   Eigen::VectorXd tau = law->compute(state, reference);   // joint torque [N m]
//   LyapunovReport v = law->lyapunov(state, reference);     // V, V' predicted, certificate
//
// No law knows of LCM or of the plant; every law computes with its own model (the context's),
// which may differ from the robot's (a payload error), and says when that voids its certificate.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "arm/model/data.hpp"
#include "arm/model/model.hpp"
#include "arm/task/objective.hpp"

namespace arm::controller {

/// Thrown by compute() and lyapunov() for states of the wrong size or non-finite values, and
/// by calls out of lifecycle order (compute before configure and activate).
class ControlError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The shape a parameter's values take.
enum class ParameterShape {
  kScalar,    ///< one value
  kPerJoint,  ///< one value per joint (a single value is broadcast to every joint)
  kMatrix,    ///< a symmetric dof x dof gain matrix: 1 value (times I), dof values (diagonal),
              ///< or dof*dof values (row major). Its range applies to its eigenvalues.
};

/// A named, ranged parameter. Defaults are the documented defaults of the law.
struct ParameterSpec {
  std::string name;
  std::string unit;  ///< e.g. "N m/rad"
  ParameterShape shape = ParameterShape::kScalar;
  double lower = -std::numeric_limits<double>::infinity();
  double upper = std::numeric_limits<double>::infinity();
  bool lower_exclusive = false;  ///< true: value > lower (gains that must be positive)
  double default_value = 0.0;    ///< broadcast to the shape (matrix: default * I)
  std::string description;
};

/// Parameter values as given by a person, a scenario or a message: name -> values. A key
/// "name[j]" (0-based joint index, one value) sets joint j of a per-joint parameter, the other
/// joints keep the plain "name" entry or the default (controller_select_t's convention).
using ParameterValues = std::map<std::string, std::vector<double>>;

/// Validated parameters, every spec present (defaults filled in), shaped: scalar 1x1,
/// per-joint dof x 1, matrix dof x dof.
class Parameters {
 public:
  [[nodiscard]] double scalar(const std::string& name) const;
  [[nodiscard]] Eigen::VectorXd vector(const std::string& name) const;
  [[nodiscard]] const Eigen::MatrixXd& matrix(const std::string& name) const;
  [[nodiscard]] const std::map<std::string, Eigen::MatrixXd>& all() const { return values_; }
  void set(const std::string& name, Eigen::MatrixXd value) { values_[name] = std::move(value); }

 private:
  std::map<std::string, Eigen::MatrixXd> values_;
};

/// What a law computes with: its own model, the control period, limits.
struct ControlContext {
  /// The controller's model of the arm (may be a p-hat model from model::with_parameters).
  model::Model model;
  /// The robot's model: its robot file's, plus what the plant announced since (a payload; see
  /// ControlLaw::update_robot_model). The laws judge their certificate's hypotheses against it
  /// (k-hat = k, exact model, over sampled configurations in the joint range) and evaluate V
  /// with its M where the theorem's V has the arm's M. Absent: the hypotheses are judged against
  /// `model` itself, and the report says so.
  std::optional<model::Model> robot_model;
  double dt = 1e-3;  ///< [s] control period (one command per period, held)
  /// [N m] per-joint torque limit the command will meet downstream; empty: none. Laws do not
  /// clip (clipping voids every certificate); the open-loop stop impulse is checked against it.
  Eigen::VectorXd torque_limit;
};

/// The measured joint state a command answers.
struct JointState {
  double time = 0.0;   ///< [s]
  Eigen::VectorXd q;   ///< [rad]
  Eigen::VectorXd qd;  ///< [rad/s]
};

/// A task-space reference for the end effector (laws with h = g, sec. 5.2.1).
struct TaskReference {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();  ///< end effector in the base frame
  Eigen::Matrix<double, 6, 1> velocity = Eigen::Matrix<double, 6, 1>::Zero();  ///< [m/s, rad/s]
  Eigen::Matrix<double, 6, 1> acceleration =
      Eigen::Matrix<double, 6, 1>::Zero();  ///< [m/s^2, rad/s^2], linear then angular, base axes
};

/// The reference: a set point (qd, qdd empty or zero) or a point of a joint-space trajectory;
/// task-space laws use `task` when given, else map the joint reference through g(q). The
/// task-encoding laws (sec. 4) follow `objective` instead and ignore q, qd, qdd.
struct Reference {
  Eigen::VectorXd q;    ///< [rad]
  Eigen::VectorXd qd;   ///< [rad/s]; empty means zero
  Eigen::VectorXd qdd;  ///< [rad/s^2]; empty means zero
  std::optional<TaskReference> task;
  /// The task objective eps~(q) (validated for this robot); null: none received. Shared, so a
  /// law can tell a new objective from the one it holds by the pointer.
  std::shared_ptr<const task::Objective> objective;
};

/// The law's Lyapunov function at a state, as the law's own model evaluates it.
struct LyapunovReport {
  double value = std::numeric_limits<double>::quiet_NaN();  ///< V [unit]
  std::string unit = "J";  ///< unit of V (rad^2/s^2 for the laws normalised by M, rad^2 open loop)
  std::optional<double> derivative;  ///< V' predicted along the closed loop [unit/s], if any
  bool certified = false;  ///< V is a Lyapunov function of this closed loop (under the model)
  std::string reason;      ///< why not certified (empty when certified)
  std::string equation;    ///< where V comes from in Koditschek (1987), e.g. "eq. 5"
  /// |e| as the law's certificate defines it (rad and rad/s stacked), for laws with an envelope.
  std::optional<double> error_norm;
  /// |D_e V| |q''| [unit/s^2], for laws that give it: the sampled state's q' is the mean velocity
  /// over the last sample interval (a time-stepping plant advances q by h q'(t+h); an encoder's
  /// backward difference measures the same), half a step behind q, so along the samples
  /// d/dt e = e' + (h/2) q'' and the measured slope of V exceeds the continuous V' by up to
  /// (h/2) |D_e V| |q''| (LyapunovMonitor adds that to its tolerance).
  std::optional<double> half_step_rate;
};

/// What an envelope needs beyond the law's own parameters and model.
struct EnvelopeRequest {
  double e0_norm = 0.0;                ///< |e| where the envelope starts (law-defined error)
  double reference_speed_bound = 0.0;  ///< delta_0 of Theorem 4: bound on |q_r'| [rad/s]
  double disturbance_bound = 0.0;      ///< delta_0 of sec. 2.2.2: bound on |d| [rad/s^2]
  double domain_radius = 1.0;          ///< radius of the domain the proof needs [rad, rad/s]
};

/// A law's error envelope |e(t)| <= exp(-decay_rate t) chi + ultimate from the start of the
/// request, or the reason it has none here.
struct CertificateEnvelope {
  bool valid = false;
  std::string reason;
  std::string equation;  ///< e.g. "Theorem 4, Proposition 5, eq. 26"
  double decay_rate = 0.0, chi = 0.0, ultimate = 0.0;
  [[nodiscard]] double at(double t) const;
};

/// An adaptive law's parameter estimate: what it has learnt so far and, when the
/// truth is known, how far that is from it. The coordinates are the law's own: the inertial
/// parameters p of model/parameters.hpp (10 per body) for the regressor laws, the gains
/// [alpha, beta, gamma] for the 1-DOF MRAC. Non-adaptive laws have none.
struct ParameterEstimate {
  std::vector<std::string> names;  ///< one per entry, e.g. "link2.m", "link2.m_cx", "alpha"
  std::vector<std::string> units;  ///< one per entry, e.g. "kg", "kg m", "kg m^2", "N m/rad"
  Eigen::VectorXd estimate;        ///< p-hat after the last compute() (after activate(): p-hat(0))
  /// The true parameters in the same coordinates: parameter_truth(*context().robot_model) when
  /// the context has a robot model; nullopt otherwise.
  std::optional<Eigen::VectorXd> truth;
  std::optional<double> error_norm;  ///< |p-hat - p| (Euclidean, over `adapted` entries) with truth
  std::vector<bool> adapted;  ///< entries the adaptive law moves (others stay at their start)
  /// Times since activate() that a guard or projection changed M-hat or p-hat (see the law).
  long interventions = 0;
};

struct ConfigureResult {
  bool ok = true;
  std::string reason;  ///< names the parameter (or the robot property) that was refused
};

/// The interface. configure() validates the values against parameter_specs() (unknown names,
/// sizes, NaN/Inf, ranges, symmetric positive definite matrices) before the law's own checks
/// (can this robot run it); activate() initialises from the state so that taking over does not
/// jump; compute() and lyapunov() check their inputs' sizes and finiteness.
class ControlLaw {
 public:
  virtual ~ControlLaw() = default;
  ControlLaw() = default;
  ControlLaw(const ControlLaw&) = delete;
  ControlLaw& operator=(const ControlLaw&) = delete;

  [[nodiscard]] virtual std::string name() const = 0;
  [[nodiscard]] virtual std::string description() const = 0;
  [[nodiscard]] virtual std::string equation()
      const = 0;  ///< Koditschek (1987)'s equation of the law
  [[nodiscard]] virtual std::vector<ParameterSpec> parameter_specs() const = 0;
  /// The error envelope the law's certificate gives (Theorem 2 / Theorem 4), if it has one.
  [[nodiscard]] virtual std::optional<CertificateEnvelope> envelope(
      const EnvelopeRequest& /*request*/) const {
    return std::nullopt;
  }
  /// True if compute() depends on more than (state, reference, parameters): then activate()
  /// sets that memory from the state, and re-activating restarts the law.
  [[nodiscard]] virtual bool has_memory() const { return false; }
  /// Task-encoding laws: the objective evaluated at the state of the last compute() (value,
  /// gradients, Dg, goal error), for the node's stall detection; nullptr for every other law or
  /// before the first compute() with an objective.
  [[nodiscard]] virtual const task::ObjectiveData* objective_evaluation() const { return nullptr; }

  /// Adaptive laws: the current estimate (set by activate(), moved by compute()); nullopt for
  /// the other laws and before activate().
  [[nodiscard]] virtual std::optional<ParameterEstimate> parameter_estimate() const {
    return std::nullopt;
  }
  /// Adaptive laws: the true parameters of `robot` (same joints) in the estimate's coordinates,
  /// e.g. for a plant whose payload changed at runtime; nullopt for the other laws or a robot
  /// of another structure. Compare with parameter_estimate()->estimate.
  [[nodiscard]] virtual std::optional<Eigen::VectorXd> parameter_truth(
      const model::Model& /*robot*/) const {
    return std::nullopt;
  }

  ConfigureResult configure(const ControlContext& context, const ParameterValues& values);
  void activate(const JointState& state, const Reference& reference);
  /// Joint torque [N m], one entry per joint.
  Eigen::VectorXd compute(const JointState& state, const Reference& reference);
  LyapunovReport lyapunov(const JointState& state, const Reference& reference);
  /// The robot changed (the plant announced a payload): from now on the certificate's hypotheses
  /// are judged against `robot` (same joints as the law's model). The law's own model,
  /// parameters and memory are untouched, so its commands do not change; only its reports do.
  /// Returns a refusal (and changes nothing) for a robot of another size or before configure().
  ConfigureResult update_robot_model(const model::Model& robot);

  [[nodiscard]] bool configured() const { return configured_; }
  [[nodiscard]] bool active() const { return active_; }
  [[nodiscard]] const Parameters& parameters() const { return parameters_; }
  [[nodiscard]] const ControlContext& context() const { return context_; }

 protected:
  /// The law's own checks after the generic ones; parameters() and context() are set.
  virtual ConfigureResult on_configure() { return {}; }
  virtual void on_activate(const JointState& /*state*/, const Reference& /*reference*/) {}
  /// context().robot_model was replaced (update_robot_model): re-run the hypothesis checks that
  /// on_configure() cached. Must not change what on_compute() commands.
  virtual void on_robot_model() {}
  virtual Eigen::VectorXd on_compute(const JointState& state, const Reference& reference) = 0;
  virtual LyapunovReport on_lyapunov(const JointState& state, const Reference& reference) = 0;

  model::Data& data() { return *data_; }
  /// Workspace for context().robot_model (only valid when the context has one).
  model::Data& robot_data() { return *robot_data_; }

 private:
  void check_inputs(const JointState& state, const Reference& reference, const char* what) const;

  ControlContext context_;
  Parameters parameters_;
  std::optional<model::Data> data_;
  std::optional<model::Data> robot_data_;
  bool configured_ = false;
  bool active_ = false;
};

/// Validates `values` against `specs` for an arm of `dof` joints; on success fills `out`.
ConfigureResult validate_parameters(const std::string& law, const std::vector<ParameterSpec>& specs,
                                    const ParameterValues& values, int dof, Parameters& out);

}  // namespace arm::controller
