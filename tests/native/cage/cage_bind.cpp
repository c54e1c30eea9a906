#include "marionette/cage/cage_bind.h"

#include <gtest/gtest.h>

#include <random>

#include "cage_testing.h"
#include "marionette/error.h"

using namespace marionette;
using namespace marionette::cage;
using namespace marionette::cage::testing;

namespace {

// Brute force: the nearest of a dense sampling of every face.
double sampled_distance(const CageSurface& s, const Eigen::Vector3d& p, int n) {
  double best = 1e300;
  for (int f = 0; f < s.family().num_faces(); ++f)
    for (int i = 0; i <= n; ++i)
      for (int j = 0; j <= n; ++j) {
        Eigen::Vector3d P, du, dv;
        s.evaluate(f, double(i) / n, double(j) / n, P, du, dv);
        best = std::min(best, (P - p).norm());
      }
  return best;
}

}  // namespace

TEST(CageBind, SurfacePointsBindWithZeroOffset) {
  const auto cage = cube();
  const CageSurface s(cage.family(), cage.points);
  const Rows3<double> on = points_near(s, 300, 0.0, 9);
  const CageBinding b = cage_bind(s, on);
  for (int k = 0; k < on.rows(); ++k) EXPECT_LT(b.offsets.row(k).norm(), 1e-7) << k;
}

// Offsets (a, b, c) rebuild the closest-point vector a Du + b Dv + c N: its
// length is the distance to the surface, no larger than a dense sampling finds,
// and the vector is normal to the surface (zero a, b) away from face edges.
TEST(CageBind, OffsetsAreClosestPointDistances) {
  const auto cage = torus(6, 5, 0.1, 3);
  const CageSurface s(cage.family(), cage.points);
  const Rows3<double> near = points_near(s, 60, 0.3, 10);
  const CageBinding b = cage_bind(s, near);
  for (int k = 0; k < near.rows(); ++k) {
    Eigen::Vector3d P, du, dv;
    s.evaluate(b.faces[k], b.uv(k, 0), b.uv(k, 1), P, du, dv);
    const double d = (offset_frame(du, dv) * b.offsets.row(k).transpose()).norm();
    const double brute = sampled_distance(s, near.row(k).transpose(), 24);
    EXPECT_LE(d, brute + 1e-9);
    EXPECT_GT(d, brute - 0.05);  // the sampling's resolution
    const bool interior = b.uv.row(k).minCoeff() > 1e-9 && b.uv.row(k).maxCoeff() < 1 - 1e-9;
    if (interior) {
      EXPECT_LT(b.offsets.row(k).head<2>().norm(), 1e-8 * std::max(1.0, d));
    }
    EXPECT_NEAR((near.row(k).transpose() - P).norm(), d, 1e-12);
    EXPECT_NEAR(b.distances[k], d, 1e-9);
  }
}

TEST(CageBind, BadInputThrows) {
  const auto cage = cube();
  const CageSurface s(cage.family(), cage.points);
  Rows3<double> v = Rows3<double>::Zero(2, 3);
  v(1, 0) = NAN;
  EXPECT_THROW(cage_bind(s, v), invalid_input);
  CageBindOptions o;
  o.grid = 0;
  EXPECT_THROW(cage_bind(s, Rows3<double>::Zero(1, 3), o), invalid_input);
  EXPECT_EQ(cage_bind(s, Rows3<double>::Zero(0, 3)).faces.size(), 0);
}
