#include "marionette/math/bspline_interpolate.h"

#include <gtest/gtest.h>

#include "curve_testing.h"
#include "marionette/error.h"
#include "marionette/math/bspline.h"
#include "marionette/math/hermite_spline.h"

using namespace marionette;
using curve_testing::random_points;

namespace {
CurveRows<double> control(const CurveRows<double>& p, SplineEnds ends, const CurveVector<double>& d0 = {},
                          const CurveVector<double>& d1 = {}) {
  CurveRows<double> c;
  bspline_interpolate<double>(p, ends, d0, d1, c);
  return c;
}
CurveRows<double> eval(const CurveRows<double>& c, const CurveVector<double>& u, int derivative) {
  CurveRows<double> v(u.size(), c.cols());
  bspline<double>(c, u, derivative, v);
  return v;
}
}  // namespace

TEST(curves_bspline_interpolate, reproduces_the_points_and_end_conditions) {
  for (int trial = 0; trial < 300; ++trial) {
    const int P = curve_testing::uniform_int(2, 20), d = curve_testing::uniform_int(1, 4), m = P - 1;
    const CurveRows<double> p = random_points(P, d);
    const bool clamped = trial % 2 == 1;
    const CurveVector<double> d0 = random_points(d, 1), d1 = random_points(d, 1);
    const CurveRows<double> c = control(p, clamped ? SplineEnds::clamped : SplineEnds::natural, d0, d1);
    ASSERT_EQ(c.rows(), P + 2);
    const CurveVector<double> knots = CurveVector<double>::LinSpaced(P, 0, m);
    EXPECT_LT((eval(c, knots, 0) - p).cwiseAbs().maxCoeff(), 1e-13);
    CurveVector<double> ends(2);
    ends << 0, m;
    if (clamped) {
      const CurveRows<double> v = eval(c, ends, 1);
      EXPECT_LT((v.row(0) - d0.transpose()).cwiseAbs().maxCoeff(), 1e-13);
      EXPECT_LT((v.row(1) - d1.transpose()).cwiseAbs().maxCoeff(), 1e-13);
    } else {
      EXPECT_LT(eval(c, ends, 2).cwiseAbs().maxCoeff(), 1e-12);
    }
  }
}

TEST(curves_bspline_interpolate, is_the_c2_hermite_spline_on_uniform_knots) {
  for (int trial = 0; trial < 100; ++trial) {
    const int P = curve_testing::uniform_int(2, 15);
    const CurveRows<double> p = random_points(P, 3);
    const CurveVector<double> d0 = random_points(3, 1), d1 = random_points(3, 1), none;
    for (SplineEnds ends : {SplineEnds::natural, SplineEnds::clamped}) {
      CurveRows<double> hermite;
      hermite_spline<double>(p, none, ends, d0, d1, hermite);
      const CurveRows<double> c = control(p, ends, d0, d1);
      const CurveRows<double> slopes = eval(c, CurveVector<double>::LinSpaced(P, 0, P - 1), 1);
      EXPECT_LT((slopes - hermite).cwiseAbs().maxCoeff(), 1e-12);
    }
  }
}

TEST(curves_bspline_interpolate, rejects_bad_input) {
  CurveRows<double> c;
  const CurveVector<double> none;
  EXPECT_THROW(bspline_interpolate<double>(random_points(1, 3), SplineEnds::natural, none, none, c), invalid_input);
  EXPECT_THROW(bspline_interpolate<double>(random_points(4, 3), SplineEnds::clamped, none, none, c), invalid_input);
  CurveRows<double> p = random_points(4, 3);
  p(2, 0) = NAN;
  EXPECT_THROW(bspline_interpolate<double>(p, SplineEnds::natural, none, none, c), invalid_input);
}
