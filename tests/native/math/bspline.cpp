#include "marionette/math/bspline.h"

#include <gtest/gtest.h>

#include <cmath>

#include "curve_testing.h"
#include "marionette/error.h"

using namespace marionette;
using curve_testing::random_points;
using curve_testing::segment_end;
using curve_testing::uniform;

namespace {
// Cox-de Boor recursion for N_{i,3} on the uniform knots t_i = i - 3 (long double).
long double cox_de_boor(int i, int k, long double u) {
  const long double ti = i - 3;
  if (k == 0) return (u >= ti && u < ti + 1) ? 1.0L : 0.0L;
  return (u - ti) / k * cox_de_boor(i, k - 1, u) + (ti + k + 1 - u) / k * cox_de_boor(i + 1, k - 1, u);
}

CurveRows<double> eval(const CurveRows<double>& c, const CurveVector<double>& u, int derivative = 0) {
  CurveRows<double> v(u.size(), c.cols());
  bspline<double>(c, u, derivative, v);
  return v;
}
}  // namespace

TEST(curves_bspline, matches_cox_de_boor_on_uniform_knots) {
  for (int trial = 0; trial < 200; ++trial) {
    const int C = curve_testing::uniform_int(4, 12), d = curve_testing::uniform_int(1, 4);
    const CurveRows<double> c = random_points(C, d);
    const CurveVector<double> u = curve_testing::samples(20, 0, C - 3 - 1e-9);
    const CurveRows<double> v = eval(c, u);
    for (Eigen::Index k = 0; k < u.size(); ++k) {
      Eigen::RowVectorXd want = Eigen::RowVectorXd::Zero(d);
      for (int i = 0; i < C; ++i) want += static_cast<double>(cox_de_boor(i, 3, u[k])) * c.row(i);
      EXPECT_LT((v.row(k) - want).cwiseAbs().maxCoeff(), 1e-13);
    }
  }
}

TEST(curves_bspline, is_c2_at_the_knots_and_derivatives_match_differences) {
  for (int trial = 0; trial < 100; ++trial) {
    const int C = curve_testing::uniform_int(5, 10);
    const CurveRows<double> c = random_points(C, 3);
    CurveRows<double> seg;
    bspline_segments<double>(c, seg);
    ASSERT_EQ(seg.rows(), 4 * (C - 3));
    for (int j = 1; j < C - 3; ++j)
      for (int k = 0; k <= 2; ++k)
        EXPECT_LT((segment_end(seg, j - 1, 1.0, k, true) - segment_end(seg, j, 1.0, k, false)).cwiseAbs().maxCoeff(),
                  1e-13);
    const double u = uniform(0.01, C - 3.01), h = 1e-5;
    CurveVector<double> us(3);
    us << u - h, u, u + h;
    const CurveRows<double> f = eval(c, us), df = eval(c, us, 1), ddf = eval(c, us, 2);
    EXPECT_LT(((f.row(2) - f.row(0)) / (2 * h) - df.row(1)).cwiseAbs().maxCoeff(), 1e-8);
    EXPECT_LT(((df.row(2) - df.row(0)) / (2 * h) - ddf.row(1)).cwiseAbs().maxCoeff(), 1e-8);
  }
}

TEST(curves_bspline, at_an_integer_knot_is_the_1_4_1_average) {
  const CurveRows<double> c = random_points(7, 2);
  const CurveRows<double> v = eval(c, CurveVector<double>::LinSpaced(5, 0, 4));
  for (int j = 0; j <= 4; ++j)
    EXPECT_LT((v.row(j) - (c.row(j) + 4 * c.row(j + 1) + c.row(j + 2)) / 6).cwiseAbs().maxCoeff(), 1e-15);
}

TEST(curves_bspline, rejects_bad_input) {
  CurveRows<double> v(1, 3);
  const CurveVector<double> u = CurveVector<double>::Constant(1, 0.5);
  EXPECT_THROW(bspline<double>(random_points(3, 3), u, 0, v), invalid_input);
  EXPECT_THROW(bspline<double>(random_points(5, 3), CurveVector<double>::Constant(1, 2.01), 0, v), invalid_input);
  EXPECT_THROW(bspline<double>(random_points(5, 3), CurveVector<double>::Constant(1, -0.01), 0, v), invalid_input);
  CurveRows<double> c = random_points(5, 3);
  c(4, 2) = INFINITY;
  EXPECT_THROW(bspline<double>(c, u, 0, v), invalid_input);
}
