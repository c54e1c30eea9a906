// Google Benchmark of the FFD kernel: 1M float32 vertices inside a moved lattice
// of 2x2x2, 4x4x4 and 8x8x8 points (degrees 1, 3, 7), all threads. Reports
// vertices per second as items/s.
#include <benchmark/benchmark.h>

#include <Eigen/Geometry>
#include <random>

#include "marionette/deform/ffd.h"

namespace {

template <typename T>
void BM_ffd(benchmark::State& state) {
  const int res = static_cast<int>(state.range(0));
  const Eigen::Index n = state.range(1);
  std::mt19937 gen(7);
  std::uniform_real_distribution<double> unit(-0.5, 0.5);
  marionette::Rows3<T> V(n, 3), out(n, 3);
  for (Eigen::Index r = 0; r < n; ++r)
    for (int c = 0; c < 3; ++c) V(r, c) = static_cast<T>(unit(gen));
  const Eigen::Array3i points(res, res, res);
  marionette::Rows3<double> P(points.prod(), 3);
  for (int k = 0, p = 0; k < res; ++k)
    for (int j = 0; j < res; ++j)
      for (int i = 0; i < res; ++i, ++p)
        P.row(p) = Eigen::RowVector3d(i, j, k) / (res - 1) - Eigen::RowVector3d::Constant(0.5) +
                   0.1 * Eigen::RowVector3d(unit(gen), unit(gen), unit(gen));
  Eigen::Affine3d M = Eigen::Translation3d(0.01, 0.02, 0.0) * Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ());
  for (auto _ : state) {
    marionette::ffd<T>(V, M.matrix(), points, P, Eigen::Vector3d::Constant(-0.5),
                       Eigen::Vector3d::Constant(0.5), marionette::FfdOutside::clamped, 0.0, out);
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * n);
}

BENCHMARK_TEMPLATE(BM_ffd, float)->ArgsProduct({{2, 4, 8}, {1 << 20}})->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_TEMPLATE(BM_ffd, double)->ArgsProduct({{2, 4, 8}, {1 << 20}})->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
