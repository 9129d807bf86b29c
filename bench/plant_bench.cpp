// Timing of the plant's step (arm::plant::Plant: a Bullet multibody with the actuator layer)
// against MuJoCo 2.2.2's mj_step on the same arm, the 7-DOF panda at dt = 1 ms, and the energy
// drift of both on the same passive swing. Run with bench/run.sh.
//
// The MuJoCo arm is written from our model by mjcf_from_model (bench/mjcf_from_model.cpp);
// tests/bench/mjcf_from_model_test.cpp proves that its mass matrix and bias forces equal the
// model library's to round-off, so both simulators integrate the same rigid-body dynamics.
// MuJoCo has no motor or flexible-transmission model: its nearest equivalent of a rigid geared
// motor is joint armature = N^2 J_m (the rotor inertia reflected through the gear), and its
// friction is joint damping (viscous) plus frictionloss (symmetric Coulomb, solved as a
// constraint). Each row of the table pairs one plant configuration with that counterpart:
//
//   row                   ours (PlantOptions)                     MuJoCo
//   motors+flex+friction  defaults: motors, inductance, flexible  armature, damping, frictionloss
//                         transmissions, friction, saturation
//   motors+flex           as above, friction off                  armature
//   motors+gear           motors, rigid gear (flexible off),      armature (the exact analogue)
//                         friction off
//   rigid                 motors off (torques in), friction off   no armature
//
// The first row is the configuration (motors and transmissions) and carries its
// targets: at least 100 times faster than real time, and at most 1.5 times MuJoCo's step
// (Euler, MuJoCo's default integrator and, like Bullet's, semi-implicit). MuJoCo's RK4 is shown
// too. Timing is CPU time per step (controller included on both sides), median of 5 repetitions.
// `plant_bench --steps N --row KEY --sim ours|mujoco_euler|mujoco_rk4` runs one simulation N steps
// without timing, for callgrind's instruction counts (see run_steps).
//
// So that the arm moves, every simulation is driven by the same joint-space PD law about a
// slowly moving reference, tau = k(q0) + Kp (q_ref(t) - q) - Kd q', with gains scaled by each
// joint's link inertia (2 Hz, damping ratio 0.7) and q_ref = q0 + 0.2 rad sin(pi t + phase_i);
// the reference table is precomputed, so the law costs ~20 flops per step.
//
// Energy drift: gravity on, no friction, no motors, tau = 0, 10 s at 1 ms from rest at a
// non-equilibrium q, on the arm WITHOUT joint limits (from each of 300 seeded starts in the middle
// half of every joint range, the falling arm reached a limit within 10 s, and a limit impact would
// measure the limit model instead of the integrator). Two swings: "hanging", 0.5 rad from the
// stable hanging equilibrium, a moderate motion; "falling", from above, where the arm whips through
// and the light wrist spins fast. Reported: |E(t) - E(0)| / max_t T(t) at the end and the maximum
// over the run. Ours: Plant::mechanical_energy(). MuJoCo: the model library's kinetic + potential
// energy at MuJoCo's qpos/qvel (the test shows it equals MuJoCo's own mjData::energy to 1e-9;
// MuJoCo fills that field inside mj_step before integrating, i.e. one step late).
#include <benchmark/benchmark.h>
#include <mujoco/mujoco.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <memory>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include "arm/model/data.hpp"
#include "arm/model/dynamics.hpp"
#include "arm/model/loaders.hpp"
#include "arm/plant/plant.hpp"
#include "arm/plant/plant_options.hpp"
#include "bench_report.hpp"
#include "mjcf_from_model.hpp"

namespace {

namespace am = arm::model;
namespace ap = arm::plant;
namespace ab = arm::bench;

constexpr double kDt = 1e-3;  // [s]
constexpr int kRepetitions = 5;
constexpr double kMinTimeSeconds = 0.2;
const std::string kRobot = "panda";

// The targets of the issue, on the first row.
constexpr double kTargetRealTimeFactor = 100.0;
constexpr double kTargetRatio = 1.5;

// The PD hold.
constexpr double kHoldFrequency = 2.0 * std::numbers::pi * 2.0;  // [rad/s] closed-loop natural
constexpr double kHoldDamping = 0.7;                             // [-]
constexpr double kReferenceAmplitude = 0.2;                      // [rad]
constexpr double kReferencePeriod = 2.0;                         // [s]
// The pose panda.yaml's transmission damping is tuned at, (0, -pi/4, 0, -3pi/4, 0, pi/2, pi/4)
// rounded; the hold moves about it.
const std::vector<double> kQHold = {0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785};

// The passive swings, both from rest.
constexpr double kSwingSeconds = 10.0;
// A drift above this means the integrator pumped in energy of the order of the motion's own:
// the run is marked as a blow-up rather than a drift.
constexpr double kBlowUp = 0.5;
struct Swing {
  std::string name;
  std::vector<double> q;  // [rad]
};
const std::vector<Swing> kSwings = {
    // About 0.5 rad (joints 2, 4, 6) from the arm's stable hanging equilibrium, which is near
    // (0, 2.93, -0.03, -0.51, 0.97, 2.11, 0.13) rad (outside the panda's joint-2 limit).
    {"hanging", {0.0, 2.4, 0.0, -1.0, 1.0, 1.6, 0.1}},
    // Falling from above: the arm whips through, the light wrist spins fast.
    {"falling", {0.4, -0.6, 0.3, -1.9, 0.5, 1.4, 0.6}},
};

Eigen::VectorXd to_vector(const std::vector<double>& v) {
  return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
}

// ---------------------------------------------------------------------------------------------
// The controller both simulators run.

class Hold {
 public:
  Hold(const am::Model& model, const Eigen::VectorXd& q0) {
    am::Data data(model);
    const Eigen::MatrixXd m = am::mass_matrix(model, data, q0);
    ff_ = am::gravity(model, data, q0);
    kp_ = m.diagonal() * kHoldFrequency * kHoldFrequency;
    kd_ = m.diagonal() * 2.0 * kHoldDamping * kHoldFrequency;
    const int steps = static_cast<int>(std::lround(kReferencePeriod / kDt));
    for (int k = 0; k < steps; ++k) {
      Eigen::VectorXd r = q0;
      for (int i = 0; i < model.dof(); ++i) {
        const double phase = 2.0 * std::numbers::pi * i / model.dof();
        r[i] += kReferenceAmplitude *
                std::sin(2.0 * std::numbers::pi * k * kDt / kReferencePeriod + phase);
      }
      ref_.push_back(r);
    }
  }

  /// tau for the state (q, qd) at the current reference, then advances the reference.
  void operator()(const double* q, const double* qd, double* tau) {
    const Eigen::VectorXd& r = ref_[k_];
    for (Eigen::Index i = 0; i < r.size(); ++i) {
      tau[i] = ff_[i] + kp_[i] * (r[i] - q[i]) - kd_[i] * qd[i];
    }
    if (++k_ == ref_.size()) k_ = 0;
  }

 private:
  Eigen::VectorXd ff_, kp_, kd_;
  std::vector<Eigen::VectorXd> ref_;
  std::size_t k_ = 0;
};

// ---------------------------------------------------------------------------------------------
// The configurations.

struct Config {
  std::string key;
  std::string ours;    // what our plant simulates
  std::string mujoco;  // what MuJoCo simulates
  ap::PlantOptions plant;
  ab::MjcfOptions mj;
  bool target = false;
};

std::vector<Config> configs() {
  std::vector<Config> c;
  {
    Config k;
    k.key = "motors+flex+friction";
    k.ours = "motors, inductance, flexible transmissions, friction, saturation (defaults)";
    k.mujoco = "armature N^2 J_m, damping, frictionloss";
    k.mj.motors_as_armature = true;
    k.mj.friction = true;
    k.target = true;
    c.push_back(k);
  }
  {
    Config k;
    k.key = "motors+flex";
    k.ours = "motors, inductance, flexible transmissions, saturation; friction off";
    k.mujoco = "armature N^2 J_m";
    k.plant.friction = false;
    k.mj.motors_as_armature = true;
    k.mj.friction = false;
    c.push_back(k);
  }
  {
    Config k;
    k.key = "motors+gear";
    k.ours = "motors, inductance, rigid gear (flexible off), saturation; friction off";
    k.mujoco = "armature N^2 J_m";
    k.plant.friction = false;
    k.plant.flexible = false;
    k.mj.motors_as_armature = true;
    k.mj.friction = false;
    c.push_back(k);
  }
  {
    Config k;
    k.key = "rigid";
    k.ours = "motors off (joint torques in), saturation; friction off";
    k.mujoco = "no armature";
    k.plant.motors = false;
    k.plant.friction = false;
    k.mj.motors_as_armature = false;
    k.mj.friction = false;
    c.push_back(k);
  }
  return c;
}

const std::vector<std::pair<std::string, ab::MjIntegrator>> kIntegrators = {
    {"mujoco_euler", ab::MjIntegrator::kEuler}, {"mujoco_rk4", ab::MjIntegrator::kRk4}};

std::string benchmark_name(const std::string& key, const std::string& impl) {
  return "step/" + key + "/" + impl;
}

// ---------------------------------------------------------------------------------------------
// The simulations under test.

struct OurCase {
  std::unique_ptr<ap::Plant> plant;
  std::optional<Hold> hold;
  ap::Input input;
  std::string error;
};

struct MjCase {
  ab::MjModelPtr m;
  ab::MjDataPtr d;
  std::optional<Hold> hold;
};

void reset(OurCase& c, const am::Model& model) {
  c.plant->set_state(to_vector(kQHold), Eigen::VectorXd::Zero(model.dof()));
  c.hold.emplace(model, to_vector(kQHold));
}

void reset(MjCase& c, const am::Model& model) {
  mj_resetData(c.m.get(), c.d.get());
  for (int i = 0; i < c.m->nq; ++i) c.d->qpos[i] = kQHold[static_cast<std::size_t>(i)];
  c.hold.emplace(model, to_vector(kQHold));
}

void step(OurCase& c) {
  const ap::Measurement& y = c.plant->measurement();
  (*c.hold)(y.q.data(), y.qd.data(), c.input.value.data());
  c.plant->step(c.input);
}

void step(MjCase& c) {
  (*c.hold)(c.d->qpos, c.d->qvel, c.d->ctrl);
  mj_step(c.m.get(), c.d.get());
}

/// How far the held arm moves in 2 s (run before the timing, so that the table can show that
/// every simulation moves and stays bounded).
struct Motion {
  double travel = 0.0;  // [rad] max |q - q0|
  double speed = 0.0;   // [rad/s] max |q'|
  bool finite = true;
};

template <class Case, class Read>
Motion preflight(Case& c, const am::Model& model, Read read) {
  reset(c, model);
  Motion m;
  const Eigen::VectorXd q0 = to_vector(kQHold);
  for (int k = 0; k < 2000; ++k) {
    step(c);
    const auto [q, qd] = read(c);
    for (int i = 0; i < model.dof(); ++i) {
      if (!std::isfinite(q[i]) || !std::isfinite(qd[i])) m.finite = false;
      m.travel = std::max(m.travel, std::abs(q[i] - q0[i]));
      m.speed = std::max(m.speed, std::abs(qd[i]));
    }
    if (!m.finite) break;
  }
  reset(c, model);
  return m;
}

struct Row {
  Config config;
  OurCase ours;
  std::vector<MjCase> mujoco;  // one per kIntegrators entry
  std::optional<Motion> ours_motion;
  std::vector<Motion> mujoco_motion;
};

void register_row(Row& row) {
  const auto reg = [](const std::string& name, auto fn) {
    benchmark::RegisterBenchmark(name.c_str(), fn)
        ->Unit(benchmark::kMicrosecond)
        ->Repetitions(kRepetitions)
        ->ReportAggregatesOnly(true)
        ->MinTime(kMinTimeSeconds);
  };
  if (row.ours.plant) {
    reg(benchmark_name(row.config.key, "ours"), [&row](benchmark::State& st) {
      OurCase& c = row.ours;
      try {
        for (auto _ : st) {
          step(c);
          benchmark::DoNotOptimize(c.plant->measurement().q.data());
          benchmark::ClobberMemory();
        }
      } catch (const std::exception& e) {
        st.SkipWithError(e.what());
      }
    });
  }
  for (std::size_t k = 0; k < kIntegrators.size(); ++k) {
    reg(benchmark_name(row.config.key, kIntegrators[k].first), [&row, k](benchmark::State& st) {
      MjCase& c = row.mujoco[k];
      for (auto _ : st) {
        step(c);
        benchmark::DoNotOptimize(c.d->qpos);
        benchmark::ClobberMemory();
      }
    });
  }
}

// ---------------------------------------------------------------------------------------------
// The passive swing.

struct Drift {
  std::string swing;
  std::string simulator;
  std::string error;
  double e0 = 0.0;                 // [J]
  double max_kinetic = 0.0;        // [J]
  double at_end = 0.0;             // |E(T) - E(0)| / max T
  double maximum = 0.0;            // max_t |E(t) - E(0)| / max T
  double worst_cross_check = 0.0;  // ours only: max |mechanical_energy - model T + U| / max T
  bool finite = true;
};

/// The robot without joint limits (see the header).
am::RobotDescription without_limits(am::RobotDescription robot) {
  for (am::Body& b : robot.model.bodies) {
    b.joint.lower = -std::numeric_limits<double>::infinity();
    b.joint.upper = std::numeric_limits<double>::infinity();
  }
  return robot;
}

void finish(Drift& d, const std::vector<double>& energy) {
  double worst = 0.0;
  for (const double e : energy) worst = std::max(worst, std::abs(e - d.e0));
  d.at_end = std::abs(energy.back() - d.e0) / d.max_kinetic;
  d.maximum = worst / d.max_kinetic;
  d.worst_cross_check /= d.max_kinetic;
}

Drift swing_ours(const am::RobotDescription& robot, const Swing& swing) {
  Drift d;
  d.swing = swing.name;
  d.simulator = "ours (Bullet)";
  try {
    ap::PlantOptions o;
    o.motors = false;
    o.friction = false;
    o.dt = kDt;
    ap::Plant plant(robot, o);
    d.simulator = "ours (Bullet, " + std::to_string(plant.substeps()) + " substep" +
                  (plant.substeps() == 1 ? "" : "s") + ")";
    const am::Model& model = robot.model;
    am::Data data(model);
    plant.set_state(to_vector(swing.q), Eigen::VectorXd::Zero(model.dof()));
    d.e0 = plant.mechanical_energy();
    ap::Input zero;
    zero.value = Eigen::VectorXd::Zero(model.dof());
    const int steps = static_cast<int>(std::lround(kSwingSeconds / kDt));
    std::vector<double> energy;
    energy.reserve(static_cast<std::size_t>(steps));
    for (int k = 0; k < steps; ++k) {
      const ap::Measurement& y = plant.step(zero);
      if (!y.q.allFinite() || !y.qd.allFinite()) {
        d.finite = false;
        break;
      }
      const double e = plant.mechanical_energy();
      const double t = am::kinetic_energy(model, data, plant.truth().q, plant.truth().qd);
      const double u = am::potential_energy(model, data, plant.truth().q);
      d.max_kinetic = std::max(d.max_kinetic, t);
      d.worst_cross_check = std::max(d.worst_cross_check, std::abs(e - (t + u)));
      energy.push_back(e);
    }
    if (d.finite) finish(d, energy);
  } catch (const std::exception& e) {
    d.error = e.what();
  }
  return d;
}

Drift swing_mujoco(const am::RobotDescription& robot, const Swing& swing,
                   ab::MjIntegrator integrator, const std::string& name) {
  Drift d;
  d.swing = swing.name;
  d.simulator = name;
  try {
    ab::MjcfOptions o;
    o.friction = false;
    o.motors_as_armature = false;
    o.integrator = integrator;
    const ab::MjModelPtr m = ab::load_mjcf_string(ab::mjcf_from_model(robot, kDt, o));
    const ab::MjDataPtr md(mj_makeData(m.get()));
    const am::Model& model = robot.model;
    am::Data data(model);
    for (int i = 0; i < m->nq; ++i) md->qpos[i] = swing.q[static_cast<std::size_t>(i)];
    Eigen::Map<const Eigen::VectorXd> q(md->qpos, m->nq), qd(md->qvel, m->nv);
    const auto energy_now = [&](double* kinetic) {
      const double t = am::kinetic_energy(model, data, q, qd);
      if (kinetic != nullptr) *kinetic = t;
      return t + am::potential_energy(model, data, q);
    };
    d.e0 = energy_now(nullptr);
    const int steps = static_cast<int>(std::lround(kSwingSeconds / kDt));
    std::vector<double> energy;
    energy.reserve(static_cast<std::size_t>(steps));
    for (int k = 0; k < steps; ++k) {
      mj_step(m.get(), md.get());
      if (!q.allFinite() || !qd.allFinite()) {
        d.finite = false;
        break;
      }
      double t = 0.0;
      energy.push_back(energy_now(&t));
      d.max_kinetic = std::max(d.max_kinetic, t);
    }
    if (d.finite) finish(d, energy);
  } catch (const std::exception& e) {
    d.error = e.what();
  }
  return d;
}

// ---------------------------------------------------------------------------------------------
// Reporting.

std::string us(std::optional<double> ns) {
  if (!ns) return "-";
  char b[32];
  std::snprintf(b, sizeof(b), "%.2f", *ns * 1e-3);
  return b;
}

std::string rtf(std::optional<double> ns) {
  if (!ns || *ns <= 0) return "-";
  char b[32];
  std::snprintf(b, sizeof(b), "%.0f", kDt * 1e9 / *ns);
  return b;
}

std::string ratio(std::optional<double> a, std::optional<double> b) {
  if (!a || !b || *b <= 0) return "-";
  char s[32];
  std::snprintf(s, sizeof(s), "%.2f", *a / *b);
  return s;
}

std::string vector_text(const std::vector<double>& v) {
  std::string s = "(";
  for (std::size_t i = 0; i < v.size(); ++i) {
    char b[32];
    std::snprintf(b, sizeof(b), "%s%g", i == 0 ? "" : ", ", v[i]);
    s += b;
  }
  return s + ")";
}

std::string motion_text(const std::optional<Motion>& m) {
  if (!m) return "-";
  if (!m->finite) return "DIVERGED";
  char b[64];
  std::snprintf(b, sizeof(b), "%.2f rad, %.2f rad/s", m->travel, m->speed);
  return b;
}

void print_tables(const ab::RecordingReporter& rep, const std::vector<std::unique_ptr<Row>>& rows,
                  const std::vector<Drift>& drifts, const am::Model& model) {
  std::printf(
      "\nplant step vs MuJoCo %s mj_step: %s (%d DOF), dt = %g ms, CPU time per step, "
      "median of %d repetitions\n",
      mj_versionString(), kRobot.c_str(), model.dof(), kDt * 1e3, kRepetitions);
  std::printf("machine: %d processors (nproc), %s\n", ab::processors(), ab::cpu_model().c_str());
  std::printf("date:    %s\n\n", ab::now().c_str());
  std::printf("%-21s %4s %10s %7s %12s %7s %9s %12s %7s %9s   %s\n", "configuration", "sub",
              "ours [us]", "RTF", "Euler [us]", "RTF", "ours/Eul", "RK4 [us]", "RTF", "ours/RK4",
              "target");
  std::printf("%s\n", std::string(150, '-').c_str());
  for (const auto& r : rows) {
    const auto ours = rep.nanoseconds(benchmark_name(r->config.key, "ours"));
    const auto euler = rep.nanoseconds(benchmark_name(r->config.key, "mujoco_euler"));
    const auto rk4 = rep.nanoseconds(benchmark_name(r->config.key, "mujoco_rk4"));
    if (!ours && !euler && !rk4) continue;  // filtered out
    std::string target;
    if (r->config.target) {
      if (ours && euler) {
        const double factor = kDt * 1e9 / *ours;
        const double q = *ours / *euler;
        char b[128];
        std::snprintf(b, sizeof(b), "RTF >= %.0f: %s; ours/Euler <= %.1f: %s",
                      kTargetRealTimeFactor, factor >= kTargetRealTimeFactor ? "MET" : "NOT MET",
                      kTargetRatio, q <= kTargetRatio ? "MET" : "NOT MET");
        target = b;
      } else {
        target = "RTF >= 100, ours/Euler <= 1.5: not measured";
      }
    }
    const std::string sub = r->ours.plant ? std::to_string(r->ours.plant->substeps()) : "-";
    std::printf("%-21s %4s %10s %7s %12s %7s %9s %12s %7s %9s   %s\n", r->config.key.c_str(),
                sub.c_str(), us(ours).c_str(), rtf(ours).c_str(), us(euler).c_str(),
                rtf(euler).c_str(), ratio(ours, euler).c_str(), us(rk4).c_str(), rtf(rk4).c_str(),
                ratio(ours, rk4).c_str(), target.c_str());
  }
  std::printf(
      "\nRTF = real-time factor, dt / step time. sub = the plant's physics sub-steps per dt"
      " (MuJoCo takes one step per dt; RK4 evaluates the dynamics 4 times).\n");
  for (const auto& r : rows) {
    std::printf("  %-21s ours: %s\n  %-21s MuJoCo: %s\n", r->config.key.c_str(),
                r->config.ours.c_str(), "", r->config.mujoco.c_str());
    if (!r->ours.error.empty()) {
      std::printf("  %-21s ours NOT BUILT: %s\n", "", r->ours.error.c_str());
    }
    std::printf(
        "  %-21s motion in a 2 s preflight (max |q - q0|, max |q'|): ours %s; Euler %s; "
        "RK4 %s\n",
        "", motion_text(r->ours_motion).c_str(), motion_text(r->mujoco_motion[0]).c_str(),
        motion_text(r->mujoco_motion[1]).c_str());
  }

  std::printf(
      "\npassive swings: %s without joint limits, gravity on, no friction, no motors, "
      "tau = 0, %g s at dt = %g ms, from rest;\ndrift = |E(t) - E(0)| / max_t T(t), at "
      "the end and the maximum over the run\n",
      kRobot.c_str(), kSwingSeconds, kDt * 1e3);
  for (const Swing& s : kSwings) {
    std::printf("  %-8s q(0) = %s rad\n", s.name.c_str(), vector_text(s.q).c_str());
  }
  std::printf("\n%-8s %-26s %11s %13s %13s %13s\n", "swing", "simulator", "E(0) [J]", "max T [J]",
              "drift at end", "max drift");
  std::printf("%s\n", std::string(90, '-').c_str());
  for (const Drift& d : drifts) {
    if (!d.error.empty()) {
      std::printf("%-8s %-26s not run: %s\n", d.swing.c_str(), d.simulator.c_str(),
                  d.error.c_str());
    } else if (!d.finite) {
      std::printf("%-8s %-26s DIVERGED (non-finite state)\n", d.swing.c_str(), d.simulator.c_str());
    } else {
      std::printf("%-8s %-26s %11.4f %13.4g %13.3e %13.3e%s\n", d.swing.c_str(),
                  d.simulator.c_str(), d.e0, d.max_kinetic, d.at_end, d.maximum,
                  d.maximum > kBlowUp ? "   energy blow-up" : "");
    }
  }
  for (const Drift& d : drifts) {
    if (d.simulator.rfind("ours", 0) == 0 && d.error.empty() && d.finite) {
      std::printf(
          "%-8s ours: Plant::mechanical_energy() vs the model library's T + U at the "
          "plant's state: max difference %.2e max T\n",
          d.swing.c_str(), d.worst_cross_check);
    }
  }
  std::printf("\n");
}

}  // namespace

// --steps N --row KEY --sim ours|mujoco_euler|mujoco_rk4: N steps of one simulation of the table
// under the same PD hold, no timing, for an instruction count that a busy machine does not
// disturb: (callgrind's count at N = 3000) - (at N = 1000), divided by 2000, is one step.
int run_steps(const am::RobotDescription& robot, int argc, char** argv) {
  int steps = 0;
  std::string key, sim;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string flag = argv[i];
    if (flag == "--steps") steps = std::atoi(argv[i + 1]);
    if (flag == "--row") key = argv[i + 1];
    if (flag == "--sim") sim = argv[i + 1];
  }
  const am::Model& model = robot.model;
  for (Config config : configs()) {
    if (config.key != key) continue;
    config.plant.dt = kDt;
    double sum = 0.0;
    if (sim == "ours") {
      OurCase c;
      c.plant = std::make_unique<ap::Plant>(robot, config.plant);
      c.input.value = Eigen::VectorXd::Zero(model.dof());
      reset(c, model);
      for (int k = 0; k < steps; ++k) {
        step(c);
        sum += c.plant->measurement().q[model.dof() - 1];
      }
    } else {
      ab::MjcfOptions o = config.mj;
      o.integrator = sim == "mujoco_rk4" ? ab::MjIntegrator::kRk4 : ab::MjIntegrator::kEuler;
      MjCase c;
      c.m = ab::load_mjcf_string(ab::mjcf_from_model(robot, kDt, o));
      c.d.reset(mj_makeData(c.m.get()));
      reset(c, model);
      for (int k = 0; k < steps; ++k) {
        step(c);
        sum += c.d->qpos[model.dof() - 1];
      }
    }
    std::printf("%s %s: %d steps, sum of the last joint's q %.17g\n", key.c_str(), sim.c_str(),
                steps, sum);
    return 0;
  }
  std::fprintf(stderr, "plant_bench: --steps needs --row <configuration> and --sim\n");
  return 1;
}

int main(int argc, char** argv) {
  const bool count_only = argc > 1 && std::string(argv[1]) == "--steps";
  if (!count_only) {
    benchmark::Initialize(&argc, argv);
    if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  }

  am::RobotDescription robot;
  try {
    robot = am::load_robot(kRobot, {std::filesystem::path(ARM_SHARE_DIR) / "robots"});
  } catch (const std::exception& e) {
    std::fprintf(stderr, "plant_bench: cannot load %s: %s\n", kRobot.c_str(), e.what());
    return 1;
  }
  if (count_only) return run_steps(robot, argc, argv);
  const am::Model& model = robot.model;

  std::vector<std::unique_ptr<Row>> rows;
  for (const Config& config : configs()) {
    auto row = std::make_unique<Row>();
    row->config = config;
    row->config.plant.dt = kDt;
    try {
      row->ours.plant = std::make_unique<ap::Plant>(robot, row->config.plant);
      row->ours.input.mode = ap::InputMode::kTorque;
      row->ours.input.value = Eigen::VectorXd::Zero(model.dof());
      row->ours_motion = preflight(row->ours, model, [](OurCase& c) {
        const ap::Measurement& y = c.plant->measurement();
        return std::pair{y.q.data(), y.qd.data()};
      });
    } catch (const std::exception& e) {
      row->ours.plant.reset();
      row->ours.error = e.what();
      std::fprintf(stderr, "plant_bench: no plant for %s: %s\n", config.key.c_str(), e.what());
    }
    for (const auto& [name, integrator] : kIntegrators) {
      ab::MjcfOptions o = row->config.mj;
      o.integrator = integrator;
      MjCase c;
      c.m = ab::load_mjcf_string(ab::mjcf_from_model(robot, kDt, o));
      c.d.reset(mj_makeData(c.m.get()));
      row->mujoco_motion.push_back(preflight(c, model, [](MjCase& x) {
        return std::pair{static_cast<const double*>(x.d->qpos),
                         static_cast<const double*>(x.d->qvel)};
      }));
      row->mujoco.push_back(std::move(c));
    }
    rows.push_back(std::move(row));
  }
  for (auto& r : rows) register_row(*r);

  ab::RecordingReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();

  const am::RobotDescription free_arm = without_limits(robot);
  std::vector<Drift> drifts;
  for (const Swing& swing : kSwings) {
    drifts.push_back(swing_ours(free_arm, swing));
    for (const auto& [name, integrator] : kIntegrators) {
      drifts.push_back(
          swing_mujoco(free_arm, swing, integrator,
                       integrator == ab::MjIntegrator::kEuler ? "MuJoCo Euler" : "MuJoCo RK4"));
    }
  }

  std::fflush(stdout);
  print_tables(reporter, rows, drifts, model);
  return 0;
}
