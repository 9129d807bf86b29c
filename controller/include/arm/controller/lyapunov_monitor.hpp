// Watches a law's certificate along the sampled motion: V' measured by differencing V between
// consecutive states, compared with what the law predicts (its analytic V', or V' <= 0 where it
// claims only that). A pure class, no bus: the controller node feeds it each cycle, tests feed it
// from in-process closed loops.
//
// The test (a violation): over the interval [t_{k-1}, t_k] the measured slope
// (V_k - V_{k-1}) / (t_k - t_{k-1}) is compared with the trapezoid mean of the predicted V' at
// both ends (the mean of V' over the interval to second order in dt), plus a tolerance
//   relative_tolerance * mean |V'_predicted|  (the zero-order hold: the law's torque is held over
//                                              the interval, so V' differs at first order in dt)
//   + absolute_tolerance * max(V) / dt        (rounding of V itself, relative 1e-9 by default)
//   + dt / 2 * max half_step_rate              (the sampled q' is the mean velocity over the last
//                                               interval, half a step behind q: along the samples
//                                               d/dt e = e' + (dt/2) q'', which adds D_e V (dt/2)
//                                               q'' to the slope; for the laws that report it).
// Without the last term computed torque (eq. 32, h = I) on the Panda tracking a trapezoidal
// profile at 8.5 rad/s^2 was flagged on two thirds of its reports: with Kp = 100 the offset
// (dt/2) q'' holds |e| near (dt/2) Kd |q''| / Kp = 8.5e-4 rad, and V' measured exceeded the
// prediction by Kp e . (dt/2) q'' (2.3e-4 against 2.3e-4 rad^2/s^3 at t = 6.5 s); halving dt halves
// e and both V' terms scale alike, so the share of flagged reports did not change. Only a run of
// `persistence` consecutive excesses counts, so one noisy sample does not. Once V has fallen below
// floor_ratio (1e-6) times the largest V seen since the last reset the test stops: the error is
// then ~1e-3 of its peak, where the sampled loop's own residual takes over (a torque held over dt
// while the reference moves forces the error at order dt |q_r'''|; for computed torque on the
// 2-link tracking a 1 rad/s sine at Kp = 100 the measured V' is 27 % off the continuous-time
// prediction once V is 1.5e-7 of its peak, which the proof does not describe) and, lower still, V's
// increments are at the rounding of the state itself. The test also stops below absolute_floor,
// whatever the peak: an arm that starts at rest at its set point has a peak V made of rounding
// (1.2e-31 J measured for Slotine-Li holding the 2-link arm still), so a floor relative to it tests
// noise (1997 false CERT_VIOLATED in the first 2000 cycles of the adaptive payload scenario). The
// default, 1e-18 in V's unit (J for the energy-like V, rad^2/s^2 for the laws normalised by M,
// rad^2 open loop), is V = 1/2 k e^2 of an error e = 1.4e-9 rad or rad/s at unit weight k (1 N
// m/rad or 1 kg m^2; 1/s^2 or 1 for the normalised forms): some 1e7 times the rounding of a joint
// angle near 1 rad (2.2e-16), so V made of rounding stays below it, and far below any error a
// certificate is about (an error of 1e-6 rad at that unit weight gives V = 5e-13). In a run that
// starts away from rest the relative floor (1e-6 of a peak of 1e-3 or more) lies above it, so there
// it changes nothing.
#pragma once

#include <limits>
#include <optional>
#include <string>

namespace arm::controller {

struct LyapunovMonitorOptions {
  double relative_tolerance = 0.25;  ///< [-] of the predicted |V'|
  double absolute_tolerance = 1e-9;  ///< [-] of V per step
  int persistence = 3;               ///< consecutive excesses before a violation is declared
  double floor_ratio = 1e-6;         ///< [-] V below this fraction of its peak is not tested
  double absolute_floor = 1e-18;     ///< [V unit] V below this is not tested (rounding noise)
};

struct LyapunovSample {
  double time = 0.0;           ///< [s]
  double v = 0.0;              ///< V at this state
  std::optional<double> vdot;  ///< the law's predicted V' here, if it gives one
  bool certified = false;      ///< the law claims V is a Lyapunov function here
  /// LyapunovReport::half_step_rate [V unit/s^2], if the law gives it.
  std::optional<double> half_step_rate;
};

struct LyapunovVerdict {
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  double vdot_measured = kNaN;  ///< [V unit/s] slope over the last interval; NaN without one
  double vdot_expected =
      kNaN;                 ///< [V unit/s] the trapezoid mean of the prediction (0 if V' <= 0 only)
  double tolerance = kNaN;  ///< [V unit/s] slack of the test
  bool checked = false;     ///< the test ran on this interval (certified at both ends)
  bool violated = false;    ///< `persistence` consecutive intervals exceeded the prediction
  std::string reason;       ///< what was exceeded, by how much, for how long
};

class LyapunovMonitor {
 public:
  explicit LyapunovMonitor(LyapunovMonitorOptions options = {}) : options_(options) {}
  /// Forget the previous sample: V is not differenced across a swap, a reset or a new reference.
  void reset();
  /// The verdict for the interval ending at `sample`.
  LyapunovVerdict update(const LyapunovSample& sample);
  [[nodiscard]] long violations() const { return violations_; }  ///< intervals flagged so far
  [[nodiscard]] const LyapunovMonitorOptions& options() const { return options_; }

 private:
  LyapunovMonitorOptions options_;
  std::optional<LyapunovSample> previous_;
  double peak_ = 0.0;
  int run_ = 0;
  long violations_ = 0;
};

}  // namespace arm::controller
