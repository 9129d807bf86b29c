#include "arm/controller/lyapunov_monitor.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace arm::controller {

void LyapunovMonitor::reset() {
  previous_.reset();
  run_ = 0;
  peak_ = 0.0;
}

LyapunovVerdict LyapunovMonitor::update(const LyapunovSample& s) {
  LyapunovVerdict out;
  if (!std::isfinite(s.v)) {
    reset();
    return out;
  }
  const std::optional<LyapunovSample> prev = previous_;
  previous_ = s;
  peak_ = std::max(peak_, std::abs(s.v));
  if (!prev || !(s.time > prev->time)) {
    run_ = 0;
    return out;
  }
  const double dt = s.time - prev->time;
  out.vdot_measured = (s.v - prev->v) / dt;
  const double v_larger = std::max(std::abs(s.v), std::abs(prev->v));
  if (!s.certified || !prev->certified || v_larger < options_.floor_ratio * peak_ ||
      v_larger < options_.absolute_floor) {
    run_ = 0;
    return out;
  }
  const bool predicted =
      s.vdot && prev->vdot && std::isfinite(*s.vdot) && std::isfinite(*prev->vdot);
  const double mean = predicted ? 0.5 * (*s.vdot + *prev->vdot) : 0.0;
  const double scale = predicted ? 0.5 * (std::abs(*s.vdot) + std::abs(*prev->vdot)) : 0.0;
  out.vdot_expected = mean;
  out.tolerance = options_.relative_tolerance * scale + options_.absolute_tolerance * v_larger / dt;
  if (s.half_step_rate && prev->half_step_rate && std::isfinite(*s.half_step_rate) &&
      std::isfinite(*prev->half_step_rate)) {
    out.tolerance +=
        0.5 * dt * std::max(std::abs(*s.half_step_rate), std::abs(*prev->half_step_rate));
  }
  out.checked = true;
  if (out.vdot_measured > mean + out.tolerance) {
    ++run_;
  } else {
    run_ = 0;
  }
  if (run_ >= options_.persistence) {
    out.violated = true;
    ++violations_;
    out.reason = fmt::format(
        "V' measured {:.4g} > {} {:.4g} + tolerance {:.4g} for {} consecutive cycles (t = {:.4g} "
        "s)",
        out.vdot_measured, predicted ? "predicted" : "the claimed bound", mean, out.tolerance, run_,
        s.time);
  }
  return out;
}

}  // namespace arm::controller
