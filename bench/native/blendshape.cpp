// Google Benchmark of the blendshape kernels: the float32 mix of 16 and 64
// targets over 1M vertices, dense and sparse (each target moving a 10% region),
// and the bounded solve per frame at 100 keys / 50k vertices (after the one-time
// factorisation, which BM_blendshape_factorise times on its own).
#include <benchmark/benchmark.h>

#include <random>

#include "marionette/blendshape/blendshape_mix.h"
#include "marionette/blendshape/blendshape_solver.h"

namespace {

using marionette::Rows3;
using marionette::SparseDeltas;

void BM_blendshape_mix(benchmark::State& state) {
  const int K = static_cast<int>(state.range(0));
  const double fraction = state.range(1) / 100.0;
  const Eigen::Index n = 1 << 20;
  std::mt19937 gen(3);
  std::uniform_real_distribution<float> u(-1, 1);
  Rows3<float> base(n, 3), target(n, 3), out(n, 3);
  for (Eigen::Index i = 0; i < n; ++i)
    for (int c = 0; c < 3; ++c) base(i, c) = u(gen);
  SparseDeltas<float> D(n);
  const Eigen::Index region = static_cast<Eigen::Index>(fraction * n);
  for (int k = 0; k < K; ++k) {
    target = base;
    const Eigen::Index start = std::uniform_int_distribution<Eigen::Index>(0, n - 1)(gen);
    for (Eigen::Index r = 0; r < region; ++r) target((start + r) % n, 2) += 0.05f;
    D.add(base, target, 0.0f);
  }
  Eigen::VectorXf w = Eigen::VectorXf::LinSpaced(K, 0.1f, 0.9f);
  for (auto _ : state) {
    marionette::blendshape_mix<float>(base, D, w, out);
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * n);
}

struct SolveProblem {
  marionette::BlendshapeSolver::RowMatrix B;
  Eigen::VectorXd d, lo, hi;
};

SolveProblem solve_problem(Eigen::Index verts, int keys) {
  std::mt19937 gen(5);
  std::normal_distribution<double> g(0, 0.05);
  std::uniform_int_distribution<Eigen::Index> row(0, verts - 1);
  SolveProblem p{marionette::BlendshapeSolver::RowMatrix::Zero(3 * verts, keys), {}, Eigen::VectorXd::Zero(keys),
                 Eigen::VectorXd::Ones(keys)};
  for (int k = 0; k < keys; ++k)
    for (Eigen::Index i = 0; i < verts / 10; ++i) {
      const Eigen::Index v = row(gen);
      for (int c = 0; c < 3; ++c) p.B(3 * v + c, k) = g(gen);
    }
  const Eigen::VectorXd truth = Eigen::VectorXd::LinSpaced(keys, -0.2, 1.2);  // some out of bounds
  p.d = p.B * truth;
  return p;
}

void BM_blendshape_factorise(benchmark::State& state) {
  const SolveProblem p = solve_problem(state.range(0), static_cast<int>(state.range(1)));
  for (auto _ : state) {
    marionette::BlendshapeSolver s(p.B, p.lo, p.hi, 1e-4, 1e-3);
    benchmark::DoNotOptimize(&s);
  }
}

void BM_blendshape_solve(benchmark::State& state) {
  const SolveProblem p = solve_problem(state.range(0), static_cast<int>(state.range(1)));
  const marionette::BlendshapeSolver s(p.B, p.lo, p.hi, 1e-4, 1e-3);
  const Eigen::VectorXd prev = Eigen::VectorXd::Constant(p.lo.size(), 0.5);
  int iterations = 0;
  for (auto _ : state) {
    const auto fit = s.solve(p.d, prev);
    iterations = fit.iterations;
    benchmark::DoNotOptimize(fit.weights.data());
  }
  state.counters["active_set_steps"] = iterations;
}

BENCHMARK(BM_blendshape_mix)->ArgsProduct({{16, 64}, {100, 10}})->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_blendshape_factorise)->Args({50000, 100})->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_blendshape_solve)->Args({50000, 100})->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
