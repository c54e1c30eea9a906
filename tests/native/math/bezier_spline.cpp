#include "marionette/math/bezier_spline.h"

#include <gtest/gtest.h>

#include "curve_testing.h"
#include "marionette/error.h"
#include "marionette/math/bezier.h"
#include "marionette/math/bezier_derivative.h"

using namespace marionette;
using curve_testing::random_knots;
using curve_testing::random_points;
using curve_testing::uniform;

namespace {
CurveRows<double> spline(const CurveRows<double>& seg, int degree, const CurveVector<double>& knots,
                         const CurveVector<double>& t, int derivative = 0) {
  CurveRows<double> v(t.size(), seg.cols());
  bezier_spline<double>(seg, degree, knots, t, derivative, v);
  return v;
}
}  // namespace

TEST(curves_bezier_spline, each_segment_is_its_bezier_curve_in_local_u) {
  for (int trial = 0; trial < 200; ++trial) {
    const int n = curve_testing::uniform_int(0, 6), S = curve_testing::uniform_int(1, 6);
    const int k = curve_testing::uniform_int(0, 3);
    const CurveRows<double> seg = random_points(S * (n + 1), 3);
    const bool uniform_knots = trial % 3 == 0;
    const CurveVector<double> knots = uniform_knots ? CurveVector<double>() : random_knots(S + 1);
    for (int s = 0; s < S; ++s) {
      const double t0 = uniform_knots ? s : knots[s], t1 = uniform_knots ? s + 1 : knots[s + 1];
      const double u = uniform(0, 0.999);
      const CurveRows<double> got = spline(seg, n, knots, CurveVector<double>::Constant(1, t0 + u * (t1 - t0)), k);
      CurveRows<double> hodograph, want(1, 3);
      bezier_derivative<double>(seg.middleRows(s * (n + 1), n + 1), k, hodograph);
      bezier<double>(hodograph, CurveVector<double>::Constant(1, u), want);
      want /= std::pow(t1 - t0, k);  // chain rule d/dt = (1/h) d/du
      EXPECT_LT((got - want).cwiseAbs().maxCoeff(), 1e-11 * std::max(1.0, want.cwiseAbs().maxCoeff()));
    }
  }
}

TEST(curves_bezier_spline, derivative_matches_finite_differences_in_t) {
  for (int trial = 0; trial < 100; ++trial) {
    const int S = curve_testing::uniform_int(1, 5);
    const CurveRows<double> seg = random_points(4 * S, 2);
    const CurveVector<double> knots = random_knots(S + 1);
    const int s = curve_testing::uniform_int(0, S - 1);
    const double t = knots[s] + uniform(0.2, 0.8) * (knots[s + 1] - knots[s]), h = 1e-6;
    CurveVector<double> ts(2);
    ts << t - h, t + h;
    const CurveRows<double> f = spline(seg, 3, knots, ts);
    const CurveRows<double> d = spline(seg, 3, knots, CurveVector<double>::Constant(1, t), 1);
    EXPECT_LT(((f.row(1) - f.row(0)) / (2 * h) - d.row(0)).cwiseAbs().maxCoeff(), 1e-6 * std::max(1.0, d.norm()));
  }
}

TEST(curves_bezier_spline, knots_go_to_the_segment_that_starts_there) {
  const CurveRows<double> seg = random_points(8, 3);  // two unrelated cubic segments
  CurveVector<double> knots(3), t(3);
  knots << 0, 0.5, 2;
  t << 0, 0.5, 2;
  const CurveRows<double> v = spline(seg, 3, knots, t);
  EXPECT_LT((v.row(0) - seg.row(0)).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_LT((v.row(1) - seg.row(4)).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_LT((v.row(2) - seg.row(7)).cwiseAbs().maxCoeff(), 1e-15);
}

TEST(curves_bezier_spline, rejects_bad_input) {
  const CurveRows<double> seg = random_points(8, 3);
  CurveRows<double> v(1, 3);
  CurveVector<double> knots(3), t = CurveVector<double>::Constant(1, 0.5);
  knots << 0, 1, 1;  // not strictly increasing
  EXPECT_THROW(bezier_spline<double>(seg, 3, knots, t, 0, v), invalid_input);
  knots << 0, 1, 2;
  EXPECT_THROW(bezier_spline<double>(seg, 3, knots.head(2), t, 0, v), invalid_input);        // too few knots
  EXPECT_THROW(bezier_spline<double>(random_points(7, 3), 3, knots, t, 0, v), invalid_input);  // not 4 per segment
  EXPECT_THROW(bezier_spline<double>(seg, 3, knots, t, -1, v), invalid_input);
  EXPECT_THROW(bezier_spline<double>(seg, bezier_max_degree + 1, knots, t, 0, v), invalid_input);
  EXPECT_THROW(bezier_spline<double>(seg, 3, knots, CurveVector<double>::Constant(1, 2.5), 0, v), invalid_input);
  EXPECT_THROW(bezier_spline<double>(seg, 3, knots, CurveVector<double>::Constant(1, NAN), 0, v), invalid_input);
  knots[1] = NAN;
  EXPECT_THROW(bezier_spline<double>(seg, 3, knots, t, 0, v), invalid_input);
}
