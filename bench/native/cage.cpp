// Google Benchmark of the spline-cage kernels on a closed box cage of
// 6 (k + 1)^2 quads (k = 12: 1014 faces, 8 extraordinary corners) around a
// relief grid of n vertices: binding (best-first search + Newton) and one
// deformation frame (prepared patch lookups), all threads. items/s = vertices/s.
#include <benchmark/benchmark.h>

#include <cmath>
#include <map>
#include <memory>

#include "marionette/cage/cage_deform.h"
#include "marionette/cage/osd/catmull_clark_family.h"

namespace {

using namespace marionette::cage;
using namespace marionette::cage::osd;
using marionette::Rows3;

struct Box {
  std::vector<int> sizes, verts;
  Rows3<double> points;
};

// Each face of the box [-1.15, 1.15]^2 x [-0.4, 0.4] split k + 1 times per side, welded.
Box box(int k) {
  Box b;
  std::map<std::array<long, 3>, int> ids;
  std::vector<Eigen::RowVector3d> pts;
  auto id = [&](Eigen::Vector3d p) {
    const std::array<long, 3> key{std::lround(p.x() * 1e6), std::lround(p.y() * 1e6), std::lround(p.z() * 1e6)};
    auto it = ids.find(key);
    if (it != ids.end()) return it->second;
    pts.push_back(p.transpose());
    return ids[key] = int(pts.size()) - 1;
  };
  const int n = k + 1;
  for (int axis = 0; axis < 3; ++axis)
    for (int side : {-1, 1}) {
      const int a = (axis + 1) % 3, c = (axis + 2) % 3;  // (a, c, axis) right-handed: normal along +axis
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
          int quad[4];
          const int corners[4][2] = {{i, j}, {i + 1, j}, {i + 1, j + 1}, {i, j + 1}};
          for (int q = 0; q < 4; ++q) {
            Eigen::Vector3d p;
            p[axis] = side;
            p[a] = -1 + 2.0 * corners[q][0] / n;
            p[c] = -1 + 2.0 * corners[q][1] / n;
            quad[side > 0 ? q : 3 - q] = id(p);
          }
          b.sizes.push_back(4);
          b.verts.insert(b.verts.end(), quad, quad + 4);
        }
    }
  b.points.resize(Eigen::Index(pts.size()), 3);
  for (size_t r = 0; r < pts.size(); ++r) b.points.row(Eigen::Index(r)) = pts[r].cwiseProduct(Eigen::RowVector3d(1.15, 1.15, 0.4));
  return b;
}

Rows3<double> relief_grid(Eigen::Index n) {
  const int side = int(std::lround(std::sqrt(double(n))));
  Rows3<double> V(Eigen::Index(side) * side, 3);
  for (int i = 0; i < side; ++i)
    for (int j = 0; j < side; ++j) {
      const double x = -1 + 2.0 * i / (side - 1), y = -1 + 2.0 * j / (side - 1);
      V.row(Eigen::Index(i) * side + j) << x, y, 0.2 * std::sin(3 * x) * std::cos(2 * y);
    }
  return V;
}

void BM_cage_bind(benchmark::State& state) {
  const Box b = box(12);
  const auto family = std::make_shared<CatmullClarkFamily>(int(b.points.rows()), b.sizes, b.verts);
  const CageSurface rest(family, b.points);
  const Rows3<double> mesh = relief_grid(state.range(0));
  for (auto _ : state) {
    CageBinding out = cage_bind(rest, mesh);
    benchmark::DoNotOptimize(out.faces.data());
  }
  state.SetItemsProcessed(state.iterations() * mesh.rows());
}

void BM_cage_deform(benchmark::State& state) {
  const Box b = box(12);
  const auto family = std::make_shared<CatmullClarkFamily>(int(b.points.rows()), b.sizes, b.verts);
  const Rows3<double> mesh = relief_grid(state.range(0));
  const CageBinding binding = cage_bind(CageSurface(family, b.points), mesh);
  std::vector<SurfaceFamily::PatchRef> refs;
  cage_prepare(*family, binding, refs);
  Rows3<double> moved = b.points;
  Rows3<float> out(mesh.rows(), 3);
  int step = 0;
  for (auto _ : state) {
    moved(0, 2) = b.points(0, 2) + 0.01 * (++step % 7);
    cage_deform(CageSurface(family, moved), binding, refs, out);  // the patch points too: a whole frame
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * mesh.rows());
}

BENCHMARK(BM_cage_bind)->Arg(100000)->Arg(1000000)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);
BENCHMARK(BM_cage_deform)->Arg(100000)->Arg(1000000)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
