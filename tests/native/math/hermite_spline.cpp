#include "marionette/math/hermite_spline.h"

#include <gtest/gtest.h>

#include "curve_testing.h"
#include "marionette/error.h"
#include "marionette/math/hermite_segments.h"

using namespace marionette;
using curve_testing::random_knots;
using curve_testing::random_points;
using curve_testing::segment_end;
using curve_testing::spacing;

namespace {
CurveRows<double> tangents(const CurveRows<double>& p, const CurveVector<double>& knots, SplineEnds ends,
                           const CurveVector<double>& d0 = {}, const CurveVector<double>& d1 = {}) {
  CurveRows<double> v;
  hermite_spline<double>(p, knots, ends, d0, d1, v);
  return v;
}
CurveRows<double> segments(const CurveRows<double>& p, const CurveRows<double>& v, const CurveVector<double>& knots) {
  CurveRows<double> seg;
  hermite_segments<double>(p, v, knots, seg);
  return seg;
}
}  // namespace

TEST(curves_hermite_spline, is_c2_with_the_requested_ends) {
  for (int trial = 0; trial < 300; ++trial) {
    const int P = curve_testing::uniform_int(2, 12), d = curve_testing::uniform_int(1, 4), m = P - 1;
    const CurveRows<double> p = random_points(P, d);
    const CurveVector<double> knots = trial % 3 == 0 ? CurveVector<double>() : random_knots(P);
    const bool clamped = trial % 2 == 0;
    const CurveVector<double> d0 = random_points(d, 1), d1 = random_points(d, 1);
    const CurveRows<double> v = tangents(p, knots, clamped ? SplineEnds::clamped : SplineEnds::natural, d0, d1);
    const CurveRows<double> seg = segments(p, v, knots);
    for (int i = 1; i < m; ++i) {  // second derivatives agree across every interior knot
      const Eigen::RowVectorXd left = segment_end(seg, i - 1, spacing(knots, i - 1), 2, true);
      const Eigen::RowVectorXd right = segment_end(seg, i, spacing(knots, i), 2, false);
      EXPECT_LT((left - right).cwiseAbs().maxCoeff(), 1e-10 * std::max(1.0, left.cwiseAbs().maxCoeff()));
    }
    if (clamped) {
      EXPECT_LT((v.row(0) - d0.transpose()).cwiseAbs().maxCoeff(), 1e-15);
      EXPECT_LT((v.row(m) - d1.transpose()).cwiseAbs().maxCoeff(), 1e-15);
    } else {
      EXPECT_LT(segment_end(seg, 0, spacing(knots, 0), 2, false).cwiseAbs().maxCoeff(), 1e-10);
      EXPECT_LT(segment_end(seg, m - 1, spacing(knots, m - 1), 2, true).cwiseAbs().maxCoeff(), 1e-10);
    }
  }
}

TEST(curves_hermite_spline, uniform_knots_satisfy_the_1_4_1_system_of_the_notes) {
  for (int trial = 0; trial < 100; ++trial) {
    const int P = curve_testing::uniform_int(3, 15);
    const CurveRows<double> p = random_points(P, 3);
    const CurveRows<double> v = tangents(p, CurveVector<double>(), SplineEnds::natural);
    for (int j = 0; j + 2 < P; ++j)
      EXPECT_LT((v.row(j) + 4 * v.row(j + 1) + v.row(j + 2) - 3 * (p.row(j + 2) - p.row(j))).cwiseAbs().maxCoeff(),
                1e-12);
    EXPECT_LT((2 * v.row(0) + v.row(1) - 3 * (p.row(1) - p.row(0))).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT((v.row(P - 2) + 2 * v.row(P - 1) - 3 * (p.row(P - 1) - p.row(P - 2))).cwiseAbs().maxCoeff(), 1e-12);
  }
}

TEST(curves_hermite_spline, clamped_reproduces_a_cubic_polynomial) {
  // A cubic is C2, so it is the unique clamped interpolant of its own samples and slopes.
  for (int trial = 0; trial < 100; ++trial) {
    const int P = curve_testing::uniform_int(2, 10);
    const CurveRows<double> c = random_points(4, 2);  // f(t) = c0 + c1 t + c2 t^2 + c3 t^3
    const CurveVector<double> knots = random_knots(P);
    CurveRows<double> p(P, 2), slope(P, 2);
    for (int i = 0; i < P; ++i) {
      const double t = knots[i];
      p.row(i) = c.row(0) + t * c.row(1) + t * t * c.row(2) + t * t * t * c.row(3);
      slope.row(i) = c.row(1) + 2 * t * c.row(2) + 3 * t * t * c.row(3);
    }
    const CurveRows<double> v =
        tangents(p, knots, SplineEnds::clamped, slope.row(0).transpose(), slope.row(P - 1).transpose());
    EXPECT_LT((v - slope).cwiseAbs().maxCoeff(), 1e-8 * std::max(1.0, slope.cwiseAbs().maxCoeff()));
  }
}

TEST(curves_hermite_spline, natural_reproduces_a_line) {
  const CurveRows<double> ends = random_points(2, 3);
  const CurveVector<double> knots = random_knots(7);
  CurveRows<double> p(7, 3);
  for (int i = 0; i < 7; ++i) p.row(i) = ends.row(0) + knots[i] * ends.row(1);
  const CurveRows<double> v = tangents(p, knots, SplineEnds::natural);
  for (int i = 0; i < 7; ++i) EXPECT_LT((v.row(i) - ends.row(1)).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(curves_hermite_spline, stays_c2_on_very_uneven_knots) {
  // Spacings from 1e-6 to 1e3 side by side: the system stays diagonally dominant.
  for (int trial = 0; trial < 100; ++trial) {
    const int P = curve_testing::uniform_int(3, 12), m = P - 1;
    CurveVector<double> knots(P);
    knots[0] = 0;
    for (int i = 1; i < P; ++i) knots[i] = knots[i - 1] + std::pow(10.0, curve_testing::uniform(-6, 3));
    const CurveRows<double> p = random_points(P, 2);
    const CurveRows<double> v = tangents(p, knots, SplineEnds::natural);
    ASSERT_TRUE(v.allFinite());
    const CurveRows<double> seg = segments(p, v, knots);
    for (int i = 1; i < m; ++i) {
      const Eigen::RowVectorXd left = segment_end(seg, i - 1, spacing(knots, i - 1), 2, true);
      const Eigen::RowVectorXd right = segment_end(seg, i, spacing(knots, i), 2, false);
      // The check itself rounds at eps |b| / h^2 (6 (b0 - 2 b1 + b2) / h^2): compare at that scale.
      const double scale = std::max(seg.middleRows(4 * (i - 1), 4).cwiseAbs().maxCoeff() / std::pow(spacing(knots, i - 1), 2),
                                    seg.middleRows(4 * i, 4).cwiseAbs().maxCoeff() / std::pow(spacing(knots, i), 2));
      EXPECT_LT((left - right).cwiseAbs().maxCoeff(), 1e-12 * scale) << i;
    }
  }
}

TEST(curves_hermite_spline, rejects_bad_input) {
  CurveRows<double> v;
  const CurveVector<double> none, d3 = CurveVector<double>::Zero(3);
  EXPECT_THROW(hermite_spline<double>(random_points(1, 3), none, SplineEnds::natural, none, none, v), invalid_input);
  EXPECT_THROW(hermite_spline<double>(random_points(4, 3), none, SplineEnds::clamped, none, d3, v), invalid_input);
  EXPECT_THROW(hermite_spline<double>(random_points(4, 3), none, SplineEnds::clamped, d3,
                                      CurveVector<double>::Zero(2), v),
               invalid_input);
  CurveVector<double> bad = d3;
  bad[1] = NAN;
  EXPECT_THROW(hermite_spline<double>(random_points(4, 3), none, SplineEnds::clamped, d3, bad, v), invalid_input);
  CurveVector<double> knots(4);
  knots << 0, 1, 1, 2;
  EXPECT_THROW(hermite_spline<double>(random_points(4, 3), knots, SplineEnds::natural, none, none, v), invalid_input);
}
