#include "marionette/math/bezier_derivative.h"

#include <gtest/gtest.h>

#include "curve_testing.h"
#include "marionette/error.h"
#include "marionette/math/bezier.h"

using namespace marionette;
using curve_testing::random_points;
using curve_testing::uniform;

namespace {
CurveRows<double> derivative(const CurveRows<double>& p, int order) {
  CurveRows<double> d;
  bezier_derivative<double>(p, order, d);
  return d;
}
}  // namespace

TEST(curves_bezier_derivative, end_derivatives_are_n_times_the_end_legs) {
  for (int trial = 0; trial < 200; ++trial) {
    const int n = curve_testing::uniform_int(1, 30);
    const CurveRows<double> p = random_points(n + 1, 3);
    const CurveRows<double> d1 = derivative(p, 1);
    ASSERT_EQ(d1.rows(), n);
    const CurveRows<double> ends = curve_testing::bezier_at(d1, CurveVector<double>::LinSpaced(2, 0, 1));
    EXPECT_LT((ends.row(0) - double(n) * (p.row(1) - p.row(0))).cwiseAbs().maxCoeff(), 1e-12 * n);
    EXPECT_LT((ends.row(1) - double(n) * (p.row(n) - p.row(n - 1))).cwiseAbs().maxCoeff(), 1e-12 * n);
    if (n >= 2) {  // f''(0) = n (n - 1) (b2 - 2 b1 + b0)
      const CurveRows<double> d2 = derivative(p, 2);
      const CurveRows<double> at0 = curve_testing::bezier_at(d2, CurveVector<double>::Zero(1));
      EXPECT_LT((at0.row(0) - (n * (n - 1.0)) * (p.row(2) - 2 * p.row(1) + p.row(0))).cwiseAbs().maxCoeff(),
                1e-12 * n * n);
    }
  }
}

TEST(curves_bezier_derivative, matches_finite_differences) {
  for (int trial = 0; trial < 200; ++trial) {
    const int n = curve_testing::uniform_int(1, 12);
    const int order = curve_testing::uniform_int(1, 2);
    const CurveRows<double> p = random_points(n + 1, 2);
    const double u = uniform(0.1, 0.9), h = order == 1 ? 1e-5 : 1e-4;
    CurveVector<double> us(3);
    us << u - h, u, u + h;
    const CurveRows<double> f = curve_testing::bezier_at(p, us);
    const Eigen::RowVectorXd fd = order == 1 ? Eigen::RowVectorXd((f.row(2) - f.row(0)) / (2 * h))
                                             : Eigen::RowVectorXd((f.row(2) - 2 * f.row(1) + f.row(0)) / (h * h));
    const CurveRows<double> exact = curve_testing::bezier_at(derivative(p, order), CurveVector<double>::Constant(1, u));
    const double scale = std::max(1.0, exact.cwiseAbs().maxCoeff());
    EXPECT_LT((exact.row(0) - fd).cwiseAbs().maxCoeff(), (order == 1 ? 1e-7 : 1e-4) * scale) << n << " " << order;
  }
}

TEST(curves_bezier_derivative, orders_zero_and_above_the_degree) {
  const CurveRows<double> p = random_points(5, 3);
  EXPECT_EQ((derivative(p, 0) - p).cwiseAbs().maxCoeff(), 0.0);
  const CurveRows<double> zero = derivative(p, 5);
  ASSERT_EQ(zero.rows(), 1);
  EXPECT_EQ(zero.cwiseAbs().maxCoeff(), 0.0);
  // The 4th derivative of a quartic is constant: 4! times the 4th forward difference.
  const CurveRows<double> d4 = derivative(p, 4);
  ASSERT_EQ(d4.rows(), 1);
  const Eigen::RowVectorXd diff4 = p.row(4) - 4 * p.row(3) + 6 * p.row(2) - 4 * p.row(1) + p.row(0);
  EXPECT_LT((d4.row(0) - 24 * diff4).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(curves_bezier_derivative, rejects_bad_input) {
  CurveRows<double> p = random_points(4, 3), d;
  EXPECT_THROW(bezier_derivative<double>(p, -1, d), invalid_input);
  EXPECT_THROW(bezier_derivative<double>(CurveRows<double>(0, 3), 1, d), invalid_input);
  p(1, 1) = NAN;
  EXPECT_THROW(bezier_derivative<double>(p, 1, d), invalid_input);
}
