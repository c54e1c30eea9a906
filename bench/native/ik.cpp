// Google Benchmark of the IK solvers: one solve to a typical reachable target (the end
// effector of random angles in [-0.8, 0.8], from the rest pose), tolerance 1e-4 of the
// reach, for chains of 2 (limb), 10, 30 and 100 free ball-joint bones. Targets cycle
// through a fixed set of 64 so that the time is an average over targets.
#include <benchmark/benchmark.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "marionette/ik/ccd.h"
#include "marionette/ik/forward_kinematics.h"
#include "marionette/ik/jacobian_ik.h"
#include "marionette/ik/limb_ik.h"
#include "../../tests/native/ik/curved_chain.h"

namespace {

namespace ik = marionette::ik;

struct Case {
  ik::Chain<double> chain;
  std::vector<Eigen::Vector3d> targets;
};

// 64 targets: the end effector at random angles within +-spread.
Case with_targets(ik::Chain<double> chain, std::mt19937& gen, double spread) {
  std::uniform_real_distribution<double> angle(-spread, spread);
  Case c{std::move(chain), {}};
  ik::Pose<double> pose;
  for (int t = 0; t < 64; ++t) {
    ik::Vector<double> a(c.chain.dofs());
    for (auto& x : a) x = angle(gen);
    ik::forward_kinematics<double>(c.chain, a, pose);
    c.targets.push_back(pose.end());
  }
  return c;
}

Case make_case(int bones) {
  std::mt19937 gen(bones);
  std::uniform_real_distribution<double> length(0.5, 1.5);
  ik::MatrixRows<double> rest = ik::MatrixRows<double>::Zero(bones, 16);
  ik::Vector<double> lengths(bones);
  for (int i = 0; i < bones; ++i) {
    Eigen::Map<Eigen::Matrix<double, 4, 4, Eigen::RowMajor>>(rest.row(i).data()).setIdentity();
    lengths(i) = length(gen);
  }
  return with_targets(ik::make_chain<double>(rest, lengths), gen, 0.8);
}

// Times solve(target) over c's targets in turn; records mean iterations and convergence.
template <typename Solve>
void run_case(benchmark::State& state, const Case& c, Solve&& solve) {
  size_t t = 0;
  long iterations = 0, converged = 0, solves = 0;
  for (auto _ : state) {
    const auto r = solve(c.targets[t++ % c.targets.size()]);
    benchmark::DoNotOptimize(r.angles.data());
    iterations += r.iterations;
    converged += r.converged;
    ++solves;
  }
  state.counters["iterations"] = double(iterations) / double(solves);
  state.counters["converged"] = double(converged) / double(solves);
}

template <typename Solve>
void run(benchmark::State& state, Solve&& solve) {
  const Case c = make_case(int(state.range(0)));
  const double tolerance = 1e-4 * ik::reach(c.chain);
  run_case(state, c, [&](const Eigen::Vector3d& target) { return solve(c.chain, target, tolerance); });
}

void BM_ik_ccd(benchmark::State& state) {
  run(state, [](const auto& chain, const Eigen::Vector3d& target, double tolerance) {
    ik::CcdOptions<double> o;
    o.tolerance = tolerance;
    o.max_iterations = 500;
    return ik::ccd<double>(chain, target, ik::Vector<double>(), o);
  });
}

template <ik::JacobianMethod M>
void BM_ik_jacobian(benchmark::State& state) {
  run(state, [](const auto& chain, const Eigen::Vector3d& target, double tolerance) {
    ik::JacobianOptions<double> o;
    o.method = M;
    o.tolerance = tolerance;
    return ik::jacobian_ik<double>(chain, target, ik::Vector<double>(), o);
  });
}

void BM_ik_limb(benchmark::State& state) {
  run(state, [](const auto& chain, const Eigen::Vector3d& target, double tolerance) {
    ik::LimbOptions<double> o;
    o.tolerance = tolerance;
    return ik::limb_ik<double>(chain, target, Eigen::Vector3d(0, 0, 5), ik::Vector<double>(), o);
  });
}

// The add-on's case (bench/bench_ik.py): a gently curving connected chain of total length 5
// up +Z, targets at the tips of random poses with angles within +-min(0.6, 3 / N), tolerance
// 1e-5 (the chain setting's default), solved by a prepared JacobianSolver with the add-on's options.
Case curved_case(int bones) {
  std::mt19937 gen(bones);
  return with_targets(marionette::ik_testing::curved_chain(bones, 5.0), gen, std::min(0.6, 3.0 / bones));
}

void BM_ik_dls_addon(benchmark::State& state) {
  const Case c = curved_case(int(state.range(0)));
  ik::JacobianOptions<double> o;
  o.tolerance = 1e-5;
  o.max_target_step = 1.0;  // solve.MAX_TARGET_STEP
  ik::JacobianSolver<double> solver(c.chain, o);
  run_case(state, c, [&](const Eigen::Vector3d& target) { return solver.solve(target, ik::Vector<double>()); });
}

#define MARIONETTE_IK_SIZES ->Arg(2)->Arg(10)->Arg(30)->Arg(100)->Unit(benchmark::kMicrosecond)
BENCHMARK(BM_ik_ccd) MARIONETTE_IK_SIZES;
BENCHMARK_TEMPLATE(BM_ik_jacobian, ik::JacobianMethod::dls) MARIONETTE_IK_SIZES;
BENCHMARK_TEMPLATE(BM_ik_jacobian, ik::JacobianMethod::right_pinv) MARIONETTE_IK_SIZES;
BENCHMARK_TEMPLATE(BM_ik_jacobian, ik::JacobianMethod::left_pinv) MARIONETTE_IK_SIZES;
BENCHMARK_TEMPLATE(BM_ik_jacobian, ik::JacobianMethod::sdls) MARIONETTE_IK_SIZES;
BENCHMARK(BM_ik_dls_addon)->Arg(10)->Arg(30)->Arg(100)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ik_limb)->Arg(2)->Unit(benchmark::kMicrosecond);

}  // namespace
