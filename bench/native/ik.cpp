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

namespace {

namespace ik = marionette::ik;

struct Case {
  ik::Chain<double> chain;
  std::vector<Eigen::Vector3d> targets;
};

Case make_case(int bones) {
  std::mt19937 gen(bones);
  std::uniform_real_distribution<double> angle(-0.8, 0.8), length(0.5, 1.5);
  ik::MatrixRows<double> rest = ik::MatrixRows<double>::Zero(bones, 16);
  ik::Vector<double> lengths(bones);
  for (int i = 0; i < bones; ++i) {
    Eigen::Map<Eigen::Matrix<double, 4, 4, Eigen::RowMajor>>(rest.row(i).data()).setIdentity();
    lengths(i) = length(gen);
  }
  Case c{ik::make_chain<double>(rest, lengths), {}};
  ik::Pose<double> pose;
  for (int t = 0; t < 64; ++t) {
    ik::Vector<double> a(3 * bones);
    for (auto& x : a) x = angle(gen);
    ik::forward_kinematics<double>(c.chain, a, pose);
    c.targets.push_back(pose.end());
  }
  return c;
}

template <typename Solve>
void run(benchmark::State& state, Solve&& solve) {
  const Case c = make_case(int(state.range(0)));
  const double tolerance = 1e-4 * ik::reach(c.chain);
  size_t t = 0;
  long iterations = 0, converged = 0, solves = 0;
  for (auto _ : state) {
    const auto r = solve(c.chain, c.targets[t++ % c.targets.size()], tolerance);
    benchmark::DoNotOptimize(r.angles.data());
    iterations += r.iterations;
    converged += r.converged;
    ++solves;
  }
  state.counters["iterations"] = double(iterations) / double(solves);
  state.counters["converged"] = double(converged) / double(solves);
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
  const double spread = std::min(0.6, 3.0 / bones), step = 5.0 / bones;
  std::uniform_real_distribution<double> angle(-spread, spread);
  ik::MatrixRows<double> frames(bones, 16);
  Eigen::Vector3d head = Eigen::Vector3d::Zero();
  for (int i = 0; i < bones; ++i) {
    const double heading = 0.15 * std::sin(1.7 * (i + 1));
    const Eigen::Vector3d y = Eigen::Vector3d(std::sin(heading), 0.3 * std::sin(heading), std::cos(heading)).normalized();
    // A rest frame with Y along the bone (the rotation taking +Y there along the shortest arc).
    const Eigen::Matrix3d R = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitY(), y).toRotationMatrix();
    Eigen::Matrix4d M = Eigen::Matrix4d::Identity();
    M.topLeftCorner<3, 3>() = R;
    M.topRightCorner<3, 1>() = head;
    Eigen::Map<Eigen::Matrix<double, 4, 4, Eigen::RowMajor>>(frames.row(i).data()) = M;
    head += y * step;
  }
  Case c{ik::chain_from_rest_frames<double>(frames, ik::Vector<double>::Constant(bones, step)), {}};
  ik::Pose<double> pose;
  for (int t = 0; t < 64; ++t) {
    ik::Vector<double> a(3 * bones);
    for (auto& x : a) x = angle(gen);
    ik::forward_kinematics<double>(c.chain, a, pose);
    c.targets.push_back(pose.end());
  }
  return c;
}

void BM_ik_dls_addon(benchmark::State& state) {
  const Case c = curved_case(int(state.range(0)));
  ik::JacobianOptions<double> o;
  o.tolerance = 1e-5;
  o.max_target_step = 1.0;  // solve.MAX_TARGET_STEP
  ik::JacobianSolver<double> solver(c.chain, o);
  size_t t = 0;
  long iterations = 0, converged = 0, solves = 0;
  for (auto _ : state) {
    const auto r = solver.solve(c.targets[t++ % c.targets.size()], ik::Vector<double>());
    benchmark::DoNotOptimize(r.angles.data());
    iterations += r.iterations;
    converged += r.converged;
    ++solves;
  }
  state.counters["iterations"] = double(iterations) / double(solves);
  state.counters["converged"] = double(converged) / double(solves);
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
