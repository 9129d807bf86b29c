// Timing of the model library against Orocos KDL on the 7-DOF panda and the 6-DOF puma560:
// M(q), B(q,q') q' + k(q), inverse dynamics and the end-effector Jacobian. Google Benchmark does
// the timing; a reporter wrapping the console reporter records the median CPU time of every
// benchmark, and a side-by-side table is printed at the end. Run with bench/run.sh.
//
// Inputs come from a fixed pool of reproducible random states, cycled through, so that nothing can
// be constant-folded; results go through benchmark::DoNotOptimize.
#include <benchmark/benchmark.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <numbers>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "arm/model/data.hpp"
#include "arm/model/dynamics.hpp"
#include "arm/model/kinematics.hpp"
#include "arm/model/loaders.hpp"
#include "arm/model/model.hpp"
#include "bench_report.hpp"
#include "kdl_chain.hpp"

namespace {

namespace am = arm::model;

constexpr std::size_t kPoolSize = 64;  // a power of two: the index wraps with a mask
constexpr int kRepetitions = 5;
constexpr double kMinTimeSeconds = 0.2;
const std::vector<std::string> kRobots = {"panda", "puma560"};

// The target for inverse dynamics on the 7-DOF arm.
constexpr double kTargetRatio = 1.0;
constexpr double kTargetNanoseconds = 2000.0;

struct Pool {
  std::vector<Eigen::VectorXd> q, qd, qdd;
  std::vector<KDL::JntArray> kq, kqd, kqdd;
};

struct Robot {
  std::string name;
  am::RobotDescription description;
  std::unique_ptr<am::Data> data;
  std::unique_ptr<am::kdl::KdlReference> kdl;
  Pool pool;
  const am::Model& model() const { return description.model; }
};

Pool make_pool(const am::Model& model, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(-2.0, 2.0);
  Pool p;
  for (std::size_t k = 0; k < kPoolSize; ++k) {
    Eigen::VectorXd q(model.dof()), qd(model.dof()), qdd(model.dof());
    for (int i = 0; i < model.dof(); ++i) {
      const am::Joint& j = model.bodies[i].joint;
      const double lo = std::max(j.lower, -std::numbers::pi);  // as test_support.cpp
      const double hi = std::min(j.upper, std::numbers::pi);
      q[i] = std::uniform_real_distribution<double>(lo, hi)(rng);
    }
    for (int i = 0; i < model.dof(); ++i) qd[i] = unit(rng);
    for (int i = 0; i < model.dof(); ++i) qdd[i] = unit(rng);
    p.q.push_back(q);
    p.qd.push_back(qd);
    p.qdd.push_back(qdd);
    p.kq.push_back(am::kdl::to_kdl_joints(q));
    p.kqd.push_back(am::kdl::to_kdl_joints(qd));
    p.kqdd.push_back(am::kdl::to_kdl_joints(qdd));
  }
  return p;
}

std::string benchmark_name(const std::string& op, const std::string& robot,
                           const std::string& impl) {
  return op + "/" + robot + "/" + impl;
}

// ---------------------------------------------------------------------------------------------
// The operations. Each registers an "ours" and a "kdl" benchmark for one robot.

void register_robot(Robot& r) {
  const auto reg = [](const std::string& name, auto fn) {
    benchmark::RegisterBenchmark(name.c_str(), fn)
        ->Unit(benchmark::kNanosecond)
        ->Repetitions(kRepetitions)
        ->ReportAggregatesOnly(true)
        ->MinTime(kMinTimeSeconds);
  };
  const unsigned n = r.kdl->chain.getNrOfJoints();

  reg(benchmark_name("mass_matrix", r.name, "ours"), [&r](benchmark::State& st) {
    std::size_t i = 0;
    for (auto _ : st) {
      const Eigen::MatrixXd& m = am::mass_matrix(r.model(), *r.data, r.pool.q[i]);
      benchmark::DoNotOptimize(m.data());
      benchmark::ClobberMemory();
      i = (i + 1) & (kPoolSize - 1);
    }
  });
  reg(benchmark_name("mass_matrix", r.name, "kdl"), [&r, n](benchmark::State& st) {
    KDL::JntSpaceInertiaMatrix h(n);
    std::size_t i = 0;
    for (auto _ : st) {
      r.kdl->dyn.JntToMass(r.pool.kq[i], h);
      benchmark::DoNotOptimize(h.data.data());
      benchmark::ClobberMemory();
      i = (i + 1) & (kPoolSize - 1);
    }
  });

  reg(benchmark_name("coriolis+gravity", r.name, "ours"), [&r](benchmark::State& st) {
    Eigen::VectorXd bk(r.model().dof());
    std::size_t i = 0;
    for (auto _ : st) {
      bk = am::coriolis(r.model(), *r.data, r.pool.q[i], r.pool.qd[i]);
      bk += am::gravity(r.model(), *r.data, r.pool.q[i]);
      benchmark::DoNotOptimize(bk.data());
      benchmark::ClobberMemory();
      i = (i + 1) & (kPoolSize - 1);
    }
  });
  reg(benchmark_name("coriolis+gravity", r.name, "kdl"), [&r, n](benchmark::State& st) {
    KDL::JntArray c(n), g(n);
    std::size_t i = 0;
    for (auto _ : st) {
      r.kdl->dyn.JntToCoriolis(r.pool.kq[i], r.pool.kqd[i], c);
      r.kdl->dyn.JntToGravity(r.pool.kq[i], g);
      c.data += g.data;
      benchmark::DoNotOptimize(c.data.data());
      benchmark::ClobberMemory();
      i = (i + 1) & (kPoolSize - 1);
    }
  });

  reg(benchmark_name("inverse_dynamics", r.name, "ours"), [&r](benchmark::State& st) {
    std::size_t i = 0;
    for (auto _ : st) {
      const Eigen::VectorXd& tau =
          am::inverse_dynamics(r.model(), *r.data, r.pool.q[i], r.pool.qd[i], r.pool.qdd[i]);
      benchmark::DoNotOptimize(tau.data());
      benchmark::ClobberMemory();
      i = (i + 1) & (kPoolSize - 1);
    }
  });
  reg(benchmark_name("inverse_dynamics", r.name, "kdl"), [&r, n](benchmark::State& st) {
    KDL::JntArray tau(n);
    std::size_t i = 0;
    for (auto _ : st) {
      r.kdl->rne.CartToJnt(r.pool.kq[i], r.pool.kqd[i], r.pool.kqdd[i], r.kdl->wrenches, tau);
      benchmark::DoNotOptimize(tau.data.data());
      benchmark::ClobberMemory();
      i = (i + 1) & (kPoolSize - 1);
    }
  });

  // end_effector_jacobian alone (it runs the forward kinematics itself) vs JntToJac.
  reg(benchmark_name("jacobian", r.name, "ours"), [&r](benchmark::State& st) {
    std::size_t i = 0;
    for (auto _ : st) {
      const Eigen::MatrixXd& j = am::end_effector_jacobian(r.model(), *r.data, r.pool.q[i]);
      benchmark::DoNotOptimize(j.data());
      benchmark::ClobberMemory();
      i = (i + 1) & (kPoolSize - 1);
    }
  });
  reg(benchmark_name("jacobian", r.name, "kdl"), [&r, n](benchmark::State& st) {
    KDL::Jacobian j(n);
    std::size_t i = 0;
    for (auto _ : st) {
      r.kdl->jac.JntToJac(r.pool.kq[i], j);
      benchmark::DoNotOptimize(j.data.data());
      benchmark::ClobberMemory();
      i = (i + 1) & (kPoolSize - 1);
    }
  });

  // forward_kinematics + end_effector_jacobian vs JntToCart + JntToJac: pose and Jacobian.
  reg(benchmark_name("fk+jacobian", r.name, "ours"), [&r](benchmark::State& st) {
    std::size_t i = 0;
    for (auto _ : st) {
      const auto& frames = am::forward_kinematics(r.model(), *r.data, r.pool.q[i]);
      benchmark::DoNotOptimize(frames.data());
      const Eigen::MatrixXd& j = am::end_effector_jacobian(r.model(), *r.data, r.pool.q[i]);
      benchmark::DoNotOptimize(j.data());
      benchmark::ClobberMemory();
      i = (i + 1) & (kPoolSize - 1);
    }
  });
  reg(benchmark_name("fk+jacobian", r.name, "kdl"), [&r, n](benchmark::State& st) {
    KDL::Jacobian j(n);
    KDL::Frame f;
    std::size_t i = 0;
    for (auto _ : st) {
      r.kdl->fk.JntToCart(r.pool.kq[i], f);
      benchmark::DoNotOptimize(&f);
      r.kdl->jac.JntToJac(r.pool.kq[i], j);
      benchmark::DoNotOptimize(j.data.data());
      benchmark::ClobberMemory();
      i = (i + 1) & (kPoolSize - 1);
    }
  });
}

const std::vector<std::string> kOperations = {"mass_matrix", "coriolis+gravity", "inverse_dynamics",
                                              "jacobian", "fk+jacobian"};

// ---------------------------------------------------------------------------------------------
// Reporting.

using arm::bench::cpu_model;
using arm::bench::now;
using arm::bench::processors;
using arm::bench::RecordingReporter;

void print_table(const RecordingReporter& rep, const std::vector<std::unique_ptr<Robot>>& robots,
                 const std::vector<std::string>& missing) {
  std::printf("\nmodel library vs Orocos KDL: CPU time per call, median of %d repetitions\n",
              kRepetitions);
  std::printf("machine: %d processors (nproc), %s\n", processors(), cpu_model().c_str());
  std::printf("date:    %s\n\n", now().c_str());
  std::printf("%-18s %-9s %4s %15s %15s %12s   %s\n", "operation", "robot", "dof", "ours [ns/call]",
              "KDL [ns/call]", "ours/KDL", "target");
  std::printf("%s\n", std::string(100, '-').c_str());
  for (const std::string& op : kOperations) {
    for (const auto& r : robots) {
      const auto ours = rep.nanoseconds(benchmark_name(op, r->name, "ours"));
      const auto theirs = rep.nanoseconds(benchmark_name(op, r->name, "kdl"));
      if (!ours && !theirs) continue;  // filtered out
      char ours_s[32] = "-", kdl_s[32] = "-", ratio_s[32] = "-";
      if (ours) std::snprintf(ours_s, sizeof(ours_s), "%.1f", *ours);
      if (theirs) std::snprintf(kdl_s, sizeof(kdl_s), "%.1f", *theirs);
      std::optional<double> ratio;
      if (ours && theirs && *theirs > 0) {
        ratio = *ours / *theirs;
        std::snprintf(ratio_s, sizeof(ratio_s), "%.2f", *ratio);
      }
      std::string target;
      if (op == "inverse_dynamics" && r->model().dof() == 7) {
        target = "ratio <= 1.0 and < 2000 ns: ";
        if (ours && ratio)
          target += (*ratio <= kTargetRatio && *ours < kTargetNanoseconds) ? "MET" : "NOT MET";
        else
          target += "not measured";
      }
      std::printf("%-18s %-9s %4d %15s %15s %12s   %s\n", op.c_str(), r->name.c_str(),
                  r->model().dof(), ours_s, kdl_s, ratio_s, target.c_str());
    }
  }
  for (const std::string& m : missing) {
    std::printf("%-18s %-9s   robot not loaded\n", "-", m.c_str());
  }
  std::printf("\n");
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;

  std::vector<std::unique_ptr<Robot>> robots;
  std::vector<std::string> missing;
  unsigned seed = 1234u;
  for (const std::string& name : kRobots) {
    try {
      auto r = std::make_unique<Robot>();
      r->name = name;
      r->description = am::load_robot(name, {std::filesystem::path(ARM_SHARE_DIR) / "robots"});
      r->data = std::make_unique<am::Data>(r->model());
      r->kdl = std::make_unique<am::kdl::KdlReference>(r->model());
      r->pool = make_pool(r->model(), seed++);
      robots.push_back(std::move(r));
    } catch (const std::exception& e) {
      std::fprintf(stderr, "model_bench: skipping %s: %s\n", name.c_str(), e.what());
      missing.push_back(name);
    }
  }
  for (auto& r : robots) register_robot(*r);

  RecordingReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  std::fflush(stdout);
  print_table(reporter, robots, missing);
  return robots.empty() ? 1 : 0;
}
