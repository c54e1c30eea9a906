// Google Benchmark of the skinning kernels (lbs, dqs, skin_blend) on 1M vertices
// with 4 influences each (and a variable 1..8 case), 4 and 64 bones, all threads.
// items/s is vertex-influences per second (the target: >= 100 M/s on 2
// cores). Arguments: bones, influences per vertex (0: random 1..8), normals (0/1),
// non-rigid bones (0/1: a stretch on every other bone, DQS's extra path).
#include <benchmark/benchmark.h>

#include <Eigen/Geometry>
#include <random>
#include <vector>

#include "marionette/deform/dqs.h"
#include "marionette/deform/lbs.h"
#include "marionette/deform/skin_blend.h"

namespace {

using marionette::Rows3;
using marionette::SkinTransforms;

constexpr Eigen::Index kVertices = 1 << 20;

struct Scene {
  Rows3<float> V, N, U, NU;
  SkinTransforms M;
  marionette::SkinInfluences W;
  Eigen::VectorXf blend;
};

Scene make_scene(int bones, int k, bool normals, bool nonrigid) {
  std::mt19937 gen(11);
  std::uniform_real_distribution<double> unit(-1, 1);
  std::uniform_int_distribution<int> pick(0, bones - 1), count(1, 8);
  Scene s;
  s.V = Rows3<float>::NullaryExpr(kVertices, 3, [&] { return float(unit(gen)); });
  s.U.resize(kVertices, 3);
  s.N = normals ? s.V.rowwise().normalized().eval() : Rows3<float>(0, 3);
  s.NU.resize(s.N.rows(), 3);
  s.M.resize(bones, 16);
  for (int b = 0; b < bones; ++b) {
    Eigen::Affine3d m = Eigen::Translation3d(unit(gen), unit(gen), unit(gen)) *
                        Eigen::Quaterniond(unit(gen), unit(gen), unit(gen), unit(gen)).normalized();
    if (nonrigid && b % 2) m = m * Eigen::Scaling(1.2, 0.9, 1.1);
    Eigen::Map<Eigen::Matrix<double, 4, 4, Eigen::RowMajor>>(s.M.row(b).data()) = m.matrix();
  }
  Eigen::VectorXi offsets(kVertices + 1);
  std::vector<int> bone;
  std::vector<float> weight;
  offsets[0] = 0;
  for (Eigen::Index v = 0; v < kVertices; ++v) {
    const int n = k ? k : count(gen);
    for (int i = 0; i < n; ++i) {
      bone.push_back(pick(gen));
      weight.push_back(float(0.05 + 0.5 * (1 + unit(gen))));
    }
    offsets[v + 1] = static_cast<int>(bone.size());
  }
  s.W = marionette::skin_influences(offsets, Eigen::Map<Eigen::VectorXi>(bone.data(), bone.size()),
                                    Eigen::Map<Eigen::VectorXf>(weight.data(), weight.size()), bones);
  s.blend = Eigen::VectorXf::NullaryExpr(kVertices, [&] { return float(0.5 * (1 + unit(gen))); });
  return s;
}

template <typename Skin>
void run(benchmark::State& state, Skin skin) {
  Scene s = make_scene(int(state.range(0)), int(state.range(1)), state.range(2) != 0, state.range(3) != 0);
  for (auto _ : state) {
    skin(s);
    benchmark::DoNotOptimize(s.U.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * s.W.influence_count());
  state.counters["influences"] = double(s.W.influence_count());
}

void BM_lbs(benchmark::State& state) {
  run(state, [](Scene& s) { marionette::lbs<float>(s.V, s.N, s.M, s.W, s.U, s.NU); });
}
void BM_dqs(benchmark::State& state) {
  run(state, [](Scene& s) { marionette::dqs<float>(s.V, s.N, s.M, s.W, s.U, s.NU); });
}
void BM_skin_blend(benchmark::State& state) {
  run(state, [](Scene& s) { marionette::skin_blend<float>(s.V, s.N, s.M, s.W, s.blend, s.U, s.NU); });
}

// bones, influences per vertex (0: random 1..8), normals, non-rigid
void cases(benchmark::internal::Benchmark* b, bool nonrigid_too) {
  for (int bones : {4, 64}) b->Args({bones, 4, 0, 0});
  b->Args({64, 0, 0, 0})->Args({64, 4, 1, 0});
  if (nonrigid_too) b->Args({64, 4, 0, 1});
  b->Unit(benchmark::kMillisecond)->UseRealTime();
}

BENCHMARK(BM_lbs)->Apply([](auto* b) { cases(b, false); });
BENCHMARK(BM_dqs)->Apply([](auto* b) { cases(b, true); });
BENCHMARK(BM_skin_blend)->Apply([](auto* b) { cases(b, true); });

}  // namespace
