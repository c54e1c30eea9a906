// Native timings of the batch rotation kernels (no Python): serial (n below the
// parallel threshold) and parallel (1M) throughput.
#include <benchmark/benchmark.h>

#include <random>

#include "marionette/math/euler_matrix.h"
#include "marionette/math/quat_matrix.h"

using namespace marionette;

namespace {

template <typename T>
struct Data {
  RotationRows<T> angles, R, q, out3, out4, out9;
  explicit Data(Eigen::Index n) : angles(n, 3), R(n, 9), q(n, 4), out3(n, 3), out4(n, 4), out9(n, 9) {
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> u(-3.1, 3.1);
    for (Eigen::Index i = 0; i < n; ++i)
      for (int m = 0; m < 3; ++m) angles(i, m) = T(u(rng));
    euler_to_matrix<T>(angles, EulerOrder::XYZ, R);
    matrix_to_quat<T>(R, q);
  }
};

template <typename T, typename F>
void run(benchmark::State& state, F&& kernel) {
  Data<T> data(state.range(0));
  for (auto _ : state) {
    kernel(data);
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}

template <typename T>
void BM_euler_to_matrix(benchmark::State& state) {
  run<T>(state, [](Data<T>& d) { euler_to_matrix<T>(d.angles, EulerOrder::XYZ, d.out9); });
}
template <typename T>
void BM_matrix_to_euler(benchmark::State& state) {
  run<T>(state, [](Data<T>& d) { matrix_to_euler<T>(d.R, EulerOrder::XYZ, EulerSolution::first, d.out3); });
}
template <typename T>
void BM_matrix_to_quat(benchmark::State& state) {
  run<T>(state, [](Data<T>& d) { matrix_to_quat<T>(d.R, d.out4); });
}
template <typename T>
void BM_quat_to_matrix(benchmark::State& state) {
  run<T>(state, [](Data<T>& d) { quat_to_matrix<T>(d.q, d.out9); });
}

}  // namespace

#define MARIONETTE_ROTATION_BENCH(name)                                                         \
  BENCHMARK_TEMPLATE(name, float)->Arg(10000)->Arg(1000000)->Unit(benchmark::kMillisecond);  \
  BENCHMARK_TEMPLATE(name, double)->Arg(10000)->Arg(1000000)->Unit(benchmark::kMillisecond);
MARIONETTE_ROTATION_BENCH(BM_euler_to_matrix)
MARIONETTE_ROTATION_BENCH(BM_matrix_to_euler)
MARIONETTE_ROTATION_BENCH(BM_matrix_to_quat)
MARIONETTE_ROTATION_BENCH(BM_quat_to_matrix)
