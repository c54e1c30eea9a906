#include "marionette/cage/cage_polygonise.h"

#include <gtest/gtest.h>

#include <map>

#include "cage_testing.h"
#include "marionette/error.h"

using namespace marionette;
using namespace marionette::cage;
using namespace marionette::cage::testing;

// The cube's limit surface is a closed sphere: welded by position, the sampled
// mesh has V - E + F = 2, so 6 n^2 + 2 distinct vertices. Quads face outwards.
TEST(CagePolygonise, ClosedSurfaceIsWatertightAndOriented) {
  const auto cage = cube();
  const CageSurface s(cage.family(), cage.points);
  const int n = 5;
  Rows3<double> V;
  Eigen::Matrix<int, Eigen::Dynamic, 4, Eigen::RowMajor> Q;
  Params UV;
  Eigen::VectorXi faces;
  cage_polygonise(s, n, V, Q, UV, faces);
  ASSERT_EQ(V.rows(), 6 * 36);
  ASSERT_EQ(Q.rows(), 6 * 25);
  std::map<std::array<long long, 3>, int> welded;
  for (int r = 0; r < V.rows(); ++r) {
    std::array<long long, 3> key;
    for (int a = 0; a < 3; ++a) key[a] = std::llround(V(r, a) * 1e7);
    welded[key]++;
  }
  EXPECT_EQ(int(welded.size()), 6 * n * n + 2);
  for (int q = 0; q < Q.rows(); ++q) {
    const Eigen::Vector3d a = V.row(Q(q, 0)), b = V.row(Q(q, 1)), c = V.row(Q(q, 2)), d = V.row(Q(q, 3));
    const Eigen::Vector3d normal = (c - a).cross(d - b), centre = (a + b + c + d) / 4;
    EXPECT_GT(normal.dot(centre), 0) << q;  // outward on a convex closed surface
  }
  Rows3<double> P, Du, Dv;
  s.evaluate(faces, UV, P, Du, Dv);
  EXPECT_EQ((P - V).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_THROW(cage_polygonise(s, 0, V, Q, UV, faces), invalid_input);
}
