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
// `plant_bench --steps N --row KEY --sim ours|ours_rk4|mujoco_euler|mujoco_rk4` runs one simulation
// N steps without timing, for callgrind's instruction counts (see run_steps).
//
// So that the arm moves, every simulation is driven by the same joint-space PD law about a
// slowly moving reference, tau = k(q0) + Kp (q_ref(t) - q) - Kd q', with gains scaled by each
// joint's link inertia (2 Hz, damping ratio 0.7) and q_ref = q0 + 0.2 rad sin(pi t + phase_i);
// the reference table is precomputed, so the law costs ~20 flops per step.
//
// Energy drift: gravity on, no friction, no motors, tau = 0, 10 s at 1 ms from rest at a
// non-equilibrium q, on the arm WITHOUT joint limits (from each of 300 reproducible random starts
// in the middle half of every joint range, the falling arm reached a limit within 10 s, and a limit
// impact would measure the limit model instead of the integrator). Two swings: "hanging", 0.5 rad
// from the stable hanging equilibrium, a moderate motion; "falling", from above, where the arm
// whips through and the light wrist spins fast. Reported: |E(t) - E(0)| / max_t T(t) at the end and
// the maximum over the run. Ours: Plant::mechanical_energy(). MuJoCo: the model library's kinetic +
// potential energy at MuJoCo's qpos/qvel (the test shows it equals MuJoCo's own mjData::energy to
// 1e-9; MuJoCo fills that field inside mj_step before integrating, i.e. one step late).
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

#include "arm/controller/lyapunov_monitor.hpp"
#include "arm/controller/registry.hpp"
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
  // MuJoCo's model has contact disabled (mjcf_from_model.cpp): ours too, like for like.
  for (Config& k : c) k.plant.contact.enabled = false;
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
  OurCase ours_rk4;            // the same plant with plant.integrator = rk4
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
  for (OurCase* ours : {&row.ours, &row.ours_rk4}) {
    if (!ours->plant) continue;
    const std::string impl = ours == &row.ours ? "ours" : "ours_rk4";
    reg(benchmark_name(row.config.key, impl), [ours](benchmark::State& st) {
      OurCase& c = *ours;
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

Drift swing_ours(const am::RobotDescription& robot, const Swing& swing, ap::Integrator integrator) {
  Drift d;
  d.swing = swing.name;
  d.simulator = std::string("ours ") + ap::integrator_name(integrator);
  try {
    ap::PlantOptions o;
    o.motors = false;
    o.friction = false;
    o.dt = kDt;
    o.integrator = integrator;
    o.contact.enabled = false;  // as MuJoCo's model (contact disabled)
    ap::Plant plant(robot, o);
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

// ---------------------------------------------------------------------------------------------
// The plant's integrators (plant.integrator) side by side: cost, accuracy, energy, certificates.

// The step's cost under each integrator, per configuration; the goal: RK4 at most 2 x the
// semi-implicit step.
constexpr double kTargetRk4Cost = 2.0;
// The accuracy goal at 0.3 s of the passive swing [rad].
constexpr double kTargetSwingError = 1e-5;

void print_integrator_costs(const ab::RecordingReporter& rep,
                            const std::vector<std::unique_ptr<Row>>& rows) {
  std::printf(
      "plant.integrator: the step's CPU time under each integrator, same rows and PD hold as "
      "above\n");
  std::printf("%-21s %12s %10s %11s %12s %13s   %s\n", "configuration", "semi-impl [us]",
              "rk4 [us]", "rk4/semi", "MuJoCo RK4", "rk4/MuJoCo RK4", "goal rk4/semi <= 2");
  std::printf("%s\n", std::string(118, '-').c_str());
  for (const auto& r : rows) {
    const auto ours = rep.nanoseconds(benchmark_name(r->config.key, "ours"));
    const auto rk4 = rep.nanoseconds(benchmark_name(r->config.key, "ours_rk4"));
    const auto mj = rep.nanoseconds(benchmark_name(r->config.key, "mujoco_rk4"));
    if (!ours && !rk4) continue;
    const char* goal =
        !ours || !rk4 ? "not measured" : (*rk4 / *ours <= kTargetRk4Cost ? "MET" : "NOT MET");
    std::printf("%-21s %14s %10s %11s %12s %14s   %s\n", r->config.key.c_str(), us(ours).c_str(),
                us(rk4).c_str(), ratio(rk4, ours).c_str(), us(mj).c_str(), ratio(rk4, mj).c_str(),
                goal);
  }
  std::printf("\n");
}

// The passive swing of the issue that asked for a more accurate plant: rest at kAccuracyStart,
// gravity, no motors, friction or stops, 0.3 s; each simulator's q(0.3 s) against MuJoCo's RK4 at
// 0.1 ms, which the plant's own RK4 at 0.1 ms cross-checks.
const std::vector<double> kAccuracyStart = {0.3, -0.5, 0.4, -1.8, 0.2, 1.2, 0.5};
constexpr double kAccuracySeconds = 0.3;
constexpr double kReferenceDt = 1e-4;

struct SwingEnd {
  Eigen::VectorXd q;
  double energy_change = 0.0;  // [J] E(0.3 s) - E(0), the model library's T + U
  double e0 = 0.0;             // [J]
};

SwingEnd accuracy_ours(const am::RobotDescription& robot, ap::Integrator integrator, double dt) {
  ap::PlantOptions o;
  o.motors = false;
  o.friction = false;
  o.saturation = false;
  o.dt = dt;
  o.integrator = integrator;
  o.contact.enabled = false;  // as MuJoCo's model (contact disabled)
  ap::Plant plant(robot, o);
  const am::Model& model = robot.model;
  am::Data data(model);
  plant.set_state(to_vector(kAccuracyStart), Eigen::VectorXd::Zero(model.dof()));
  const auto energy = [&] {
    return am::kinetic_energy(model, data, plant.truth().q, plant.truth().qd) +
           am::potential_energy(model, data, plant.truth().q);
  };
  SwingEnd end;
  end.e0 = energy();
  const ap::Input zero{ap::InputMode::kTorque, Eigen::VectorXd::Zero(model.dof())};
  const long steps = std::lround(kAccuracySeconds / dt);
  for (long k = 0; k < steps; ++k) plant.step(zero);
  end.q = plant.truth().q;
  end.energy_change = energy() - end.e0;
  return end;
}

SwingEnd accuracy_mujoco(const am::RobotDescription& robot, ab::MjIntegrator integrator,
                         double dt) {
  ab::MjcfOptions o;
  o.friction = false;
  o.motors_as_armature = false;
  o.integrator = integrator;
  const ab::MjModelPtr m = ab::load_mjcf_string(ab::mjcf_from_model(robot, dt, o));
  const ab::MjDataPtr md(mj_makeData(m.get()));
  const am::Model& model = robot.model;
  am::Data data(model);
  for (int i = 0; i < m->nq; ++i) md->qpos[i] = kAccuracyStart[static_cast<std::size_t>(i)];
  Eigen::Map<const Eigen::VectorXd> q(md->qpos, m->nq), qd(md->qvel, m->nv);
  const auto energy = [&] {
    return am::kinetic_energy(model, data, q, qd) + am::potential_energy(model, data, q);
  };
  SwingEnd end;
  end.e0 = energy();
  const long steps = std::lround(kAccuracySeconds / dt);
  for (long k = 0; k < steps; ++k) mj_step(m.get(), md.get());
  end.q = q;
  end.energy_change = energy() - end.e0;
  return end;
}

void print_accuracy(const am::RobotDescription& free_arm) {
  const SwingEnd reference = accuracy_mujoco(free_arm, ab::MjIntegrator::kRk4, kReferenceDt);
  const SwingEnd ours_fine = accuracy_ours(free_arm, ap::Integrator::kRk4, kReferenceDt);
  std::printf(
      "passive swing accuracy: %s without joint limits, gravity, no motors or friction, from rest "
      "at q(0) = %s rad, %g s;\nreference MuJoCo RK4 at %g ms (the plant's RK4 at %g ms differs "
      "from it by %.2e rad); E(0) = %.4f J\n",
      kRobot.c_str(), vector_text(kAccuracyStart).c_str(), kAccuracySeconds, kReferenceDt * 1e3,
      kReferenceDt * 1e3, (ours_fine.q - reference.q).cwiseAbs().maxCoeff(), reference.e0);
  std::printf("%-26s %8s %22s %16s   %s\n", "simulator", "dt [ms]", "max |q - q_ref| [rad]",
              "E(T) - E(0) [J]", "goal <= 1e-5 rad");
  std::printf("%s\n", std::string(96, '-').c_str());
  const auto line = [&](const char* name, const SwingEnd& e, bool goal) {
    const double error = (e.q - reference.q).cwiseAbs().maxCoeff();
    std::printf("%-26s %8g %22.3e %16.3e   %s\n", name, kDt * 1e3, error, e.energy_change,
                goal ? (error <= kTargetSwingError ? "MET" : "NOT MET") : "");
  };
  line("ours semi_implicit_euler", accuracy_ours(free_arm, ap::Integrator::kSemiImplicitEuler, kDt),
       true);
  line("ours rk4", accuracy_ours(free_arm, ap::Integrator::kRk4, kDt), true);
  line("MuJoCo Euler", accuracy_mujoco(free_arm, ab::MjIntegrator::kEuler, kDt), false);
  line("MuJoCo RK4", accuracy_mujoco(free_arm, ab::MjIntegrator::kRk4, kDt), false);
  std::printf("\n");
}

// The certificate on a lightly damped PD run: pd_gravity (Koditschek (1987), eq. 20, Theorem 3:
// V = 1/2 e^T K1 e + 1/2 q'^T M q', V' = -q'^T K2 q'), K1 = M_ii(q_d) w^2, K2 = 2 zeta w M_ii
// (w = 2 pi 2 Hz, zeta = 0.05) on the plant without motors, friction or saturation, 10 s from
// rest 0.3 rad off the set point, one command per 1 ms step, in-process. The certificate is true
// (k-hat = k), so every violation the LyapunovMonitor reports is a false one: the sampled
// loop's (the torque held over each 1 ms while the arm moves) and the integrator's error on V.
// Reported: intervals tested, intervals over the tolerance and false violations at the monitor's
// defaults (relative tolerance 0.25, persistence 3), the violation rate, and the smallest relative
// tolerance that raises none (bisection over the recorded samples). The rows with 10 physics
// substeps per command (plant.substeps) integrate the same sampled loop 10 times finer: RK4 there
// is the sampled loop's own V', so the difference of a row from it is its integrator's part.
constexpr double kCertificateDamping = 0.05;
constexpr double kCertificateSeconds = 10.0;

struct CertificateRun {
  std::string integrator;
  std::vector<arm::controller::LyapunovSample> samples;
  std::string error;
};

CertificateRun certificate_run(const am::RobotDescription& robot, ap::Integrator integrator,
                               int substeps) {
  namespace ac = arm::controller;
  CertificateRun run;
  run.integrator = ap::integrator_name(integrator);
  if (substeps > 1) run.integrator += ", " + std::to_string(substeps) + " substeps";
  try {
    const am::Model& model = robot.model;
    const int n = model.dof();
    ap::PlantOptions o;
    o.motors = false;
    o.friction = false;
    o.saturation = false;
    o.dt = kDt;
    o.integrator = integrator;
    o.substeps = substeps;
    o.contact.enabled = false;  // as MuJoCo's model (contact disabled)
    ap::Plant plant(robot, o);
    const Eigen::VectorXd goal = to_vector(kQHold);
    Eigen::VectorXd q0 = goal;
    for (int i = 0; i < n; ++i) q0[i] += (i % 2 == 0 ? 0.3 : -0.3);
    plant.set_state(q0, Eigen::VectorXd::Zero(n));
    am::Data data(model);
    const Eigen::VectorXd m = am::mass_matrix(model, data, goal).diagonal();
    std::vector<double> kp(static_cast<std::size_t>(n)), kd(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) {
      kp[static_cast<std::size_t>(i)] = m[i] * kHoldFrequency * kHoldFrequency;
      kd[static_cast<std::size_t>(i)] = m[i] * 2.0 * kCertificateDamping * kHoldFrequency;
    }
    auto law = ac::default_registry().create("pd_gravity");
    ac::ControlContext context;
    context.model = model;
    context.robot_model = model;
    context.dt = kDt;
    const ac::ConfigureResult c = law->configure(context, {{"kp", kp}, {"kd", kd}});
    if (!c.ok) throw std::runtime_error(c.reason);
    const ac::Reference r{goal, Eigen::VectorXd::Zero(n), Eigen::VectorXd::Zero(n), {}, {}};
    const long steps = std::lround(kCertificateSeconds / kDt);
    for (long k = 0; k <= steps; ++k) {
      const ap::Measurement& y = plant.measurement();
      const ac::JointState state{plant.time(), y.q, y.qd};
      if (k == 0) law->activate(state, r);
      const Eigen::VectorXd tau = law->compute(state, r);
      const ac::LyapunovReport v = law->lyapunov(state, r);
      run.samples.push_back({state.time, v.value, v.derivative, v.certified, v.half_step_rate});
      if (k < steps) plant.step({ap::InputMode::kTorque, tau});
    }
  } catch (const std::exception& e) {
    run.error = e.what();
  }
  return run;
}

struct MonitorCount {
  long checked = 0, exceeded = 0, violations = 0;
};

// The monitor over the samples from time `from` on [s].
MonitorCount monitor(const std::vector<arm::controller::LyapunovSample>& samples,
                     double relative_tolerance, double from) {
  arm::controller::LyapunovMonitorOptions o;
  o.relative_tolerance = relative_tolerance;
  arm::controller::LyapunovMonitor m(o);
  MonitorCount count;
  for (const auto& s : samples) {
    if (s.time < from) continue;
    const auto v = m.update(s);
    count.checked += v.checked ? 1 : 0;
    count.exceeded += v.checked && v.vdot_measured > v.vdot_expected + v.tolerance ? 1 : 0;
    count.violations += v.violated ? 1 : 0;
  }
  return count;
}

// The smallest relative tolerance with no false violation from `from` on (bisection on its
// logarithm); NaN if even 100 is not enough.
double smallest_tolerance(const std::vector<arm::controller::LyapunovSample>& samples,
                          double from) {
  double lo = 1e-8, hi = 100.0;
  if (monitor(samples, hi, from).violations > 0) return std::numeric_limits<double>::quiet_NaN();
  if (monitor(samples, lo, from).violations == 0) return lo;
  while (hi / lo > 1.01) {
    const double mid = std::sqrt(lo * hi);
    (monitor(samples, mid, from).violations > 0 ? lo : hi) = mid;
  }
  return hi;
}

// The start from rest: V' = -q'^T K2 q' rises from 0 as t^2, so the trapezoid mean the monitor
// predicts over the first intervals is well above the interval's true mean (1/2 against 1/3 of
// the end value on the first), whatever the integrator; the second column leaves these out.
constexpr double kStartTransient = 0.05;  // [s]

void print_certificates(const am::RobotDescription& robot) {
  std::printf(
      "certificates on a lightly damped PD run: pd_gravity (eq. 20, Theorem 3) on %s, damping "
      "ratio %g, %g Hz, %g s from rest 0.3 rad off the set point, motors, friction, saturation and "
      "stops off, dt = %g ms, in-process;\nthe certificate is true, so every violation is false "
      "(LyapunovMonitor at its defaults: relative tolerance 0.25, persistence 3)\n",
      kRobot.c_str(), kCertificateDamping, kHoldFrequency / (2.0 * std::numbers::pi),
      kCertificateSeconds, kDt * 1e3);
  std::printf("%-32s %8s %15s %17s %15s %24s %24s\n", "integrator", "checked", "over tolerance",
              "false violations", "violation rate", "smallest tolerance, all", "from t = 50 ms on");
  std::printf("%s\n", std::string(142, '-').c_str());
  const arm::controller::LyapunovMonitorOptions defaults;
  for (const auto& [i, substeps] :
       std::vector<std::pair<ap::Integrator, int>>{{ap::Integrator::kSemiImplicitEuler, 1},
                                                   {ap::Integrator::kRk4, 1},
                                                   {ap::Integrator::kSemiImplicitEuler, 10},
                                                   {ap::Integrator::kRk4, 10}}) {
    const CertificateRun run = certificate_run(robot, i, substeps);
    if (!run.error.empty()) {
      std::printf("%-32s not run: %s\n", run.integrator.c_str(), run.error.c_str());
      continue;
    }
    const MonitorCount c = monitor(run.samples, defaults.relative_tolerance, 0.0);
    std::printf(
        "%-32s %8ld %15ld %17ld %15.2e %24.3g %24.3g\n", run.integrator.c_str(), c.checked,
        c.exceeded, c.violations,
        c.checked > 0 ? static_cast<double>(c.violations) / static_cast<double>(c.checked) : 0.0,
        smallest_tolerance(run.samples, 0.0), smallest_tolerance(run.samples, kStartTransient));
  }
  std::printf("\n");
}

// --steps N --row KEY --sim ours|ours_rk4|mujoco_euler|mujoco_rk4: N steps of one simulation of the
// table under the same PD hold, no timing, for an instruction count that a busy machine does not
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
    if (sim == "ours" || sim == "ours_rk4") {
      OurCase c;
      if (sim == "ours_rk4") config.plant.integrator = ap::Integrator::kRk4;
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
      ap::PlantOptions rk4 = row->config.plant;
      rk4.integrator = ap::Integrator::kRk4;
      row->ours_rk4.plant = std::make_unique<ap::Plant>(robot, rk4);
      row->ours_rk4.input = row->ours.input;
      reset(row->ours_rk4, model);
    } catch (const std::exception& e) {
      row->ours.plant.reset();
      row->ours_rk4.plant.reset();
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
    for (const ap::Integrator i : {ap::Integrator::kSemiImplicitEuler, ap::Integrator::kRk4}) {
      drifts.push_back(swing_ours(free_arm, swing, i));
    }
    for (const auto& [name, integrator] : kIntegrators) {
      drifts.push_back(
          swing_mujoco(free_arm, swing, integrator,
                       integrator == ab::MjIntegrator::kEuler ? "MuJoCo Euler" : "MuJoCo RK4"));
    }
  }

  std::fflush(stdout);
  print_tables(reporter, rows, drifts, model);
  print_integrator_costs(reporter, rows);
  print_accuracy(free_arm);
  print_certificates(free_arm);
  return 0;
}
