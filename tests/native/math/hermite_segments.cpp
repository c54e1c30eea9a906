#include "marionette/math/hermite_segments.h"

#include <gtest/gtest.h>

#include "curve_testing.h"
#include "marionette/error.h"
#include "marionette/math/bezier_spline.h"

using namespace marionette;
using curve_testing::random_knots;
using curve_testing::random_points;
using curve_testing::segment_end;

TEST(curves_hermite_segments, segments_interpolate_points_and_tangents) {
  for (int trial = 0; trial < 200; ++trial) {
    const int P = curve_testing::uniform_int(2, 8), d = curve_testing::uniform_int(1, 4);
    const CurveRows<double> p = random_points(P, d), v = random_points(P, d, 3);
    const CurveVector<double> knots = random_knots(P);
    CurveRows<double> seg;
    hermite_segments<double>(p, v, knots, seg);
    ASSERT_EQ(seg.rows(), 4 * (P - 1));
    for (int i = 0; i + 1 < P; ++i) {
      const double h = knots[i + 1] - knots[i];
      EXPECT_LT((segment_end(seg, i, h, 0, false) - p.row(i)).cwiseAbs().maxCoeff(), 1e-15);
      EXPECT_LT((segment_end(seg, i, h, 0, true) - p.row(i + 1)).cwiseAbs().maxCoeff(), 1e-15);
      EXPECT_LT((segment_end(seg, i, h, 1, false) - v.row(i)).cwiseAbs().maxCoeff(), 1e-12);
      EXPECT_LT((segment_end(seg, i, h, 1, true) - v.row(i + 1)).cwiseAbs().maxCoeff(), 1e-12);
    }
  }
}

TEST(curves_hermite_segments, matches_the_hermite_basis_of_the_notes) {
  for (int trial = 0; trial < 200; ++trial) {
    const CurveRows<double> p = random_points(2, 3), v = random_points(2, 3);
    CurveVector<double> knots(2);
    knots << curve_testing::uniform(-1, 1), 0.0;
    knots[1] = knots[0] + curve_testing::uniform(0.1, 3);
    const double h = knots[1] - knots[0], u = curve_testing::uniform(0, 1), u2 = u * u, u3 = u2 * u;
    CurveRows<double> seg, got(1, 3);
    hermite_segments<double>(p, v, knots, seg);
    bezier_spline<double>(seg, 3, knots, CurveVector<double>::Constant(1, knots[0] + u * h), 0, got);
    // u-tangents of the segment are h times the t-tangents.
    const Eigen::RowVectorXd want = (1 - 3 * u2 + 2 * u3) * p.row(0) + (3 * u2 - 2 * u3) * p.row(1) +
                                    (u - 2 * u2 + u3) * h * v.row(0) + (-u2 + u3) * h * v.row(1);
    EXPECT_LT((got.row(0) - want).cwiseAbs().maxCoeff(), 1e-13);
  }
}

TEST(curves_hermite_segments, rejects_bad_input) {
  CurveRows<double> seg;
  const CurveRows<double> p = random_points(3, 2);
  EXPECT_THROW(hermite_segments<double>(p, random_points(2, 2), CurveVector<double>(), seg), invalid_input);
  EXPECT_THROW(hermite_segments<double>(random_points(1, 2), random_points(1, 2), CurveVector<double>(), seg),
               invalid_input);
  CurveVector<double> knots(3);
  knots << 0, 2, 1;
  EXPECT_THROW(hermite_segments<double>(p, p, knots, seg), invalid_input);
  CurveRows<double> v = p;
  v(0, 0) = NAN;
  EXPECT_THROW(hermite_segments<double>(p, v, CurveVector<double>(), seg), invalid_input);
}
