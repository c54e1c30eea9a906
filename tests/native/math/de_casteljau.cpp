#include "marionette/math/de_casteljau.h"

#include <gtest/gtest.h>

#include <cmath>

#include "curve_testing.h"
#include "marionette/error.h"

using namespace marionette;
using curve_testing::random_points;
using curve_testing::samples;
using curve_testing::uniform;

namespace {
// sum_i b_i C(n,i) u^i (1-u)^(n-i) with std::pow in long double: the textbook definition.
Eigen::RowVectorXd bernstein_sum(const CurveRows<double>& p, double u) {
  const int n = static_cast<int>(p.rows()) - 1;
  Eigen::Matrix<long double, 1, Eigen::Dynamic> acc = Eigen::Matrix<long double, 1, Eigen::Dynamic>::Zero(p.cols());
  for (int i = 0; i <= n; ++i) {
    const long double c = std::round(std::exp(std::lgamma(n + 1.0L) - std::lgamma(i + 1.0L) - std::lgamma(n - i + 1.0L)));
    acc += (c * std::pow((long double)u, i) * std::pow(1.0L - u, n - i)) * p.row(i).cast<long double>();
  }
  return acc.cast<double>();
}

CurveRows<double> eval(const CurveRows<double>& p, const CurveVector<double>& u) {
  CurveRows<double> v(u.size(), p.cols());
  de_casteljau<double>(p, u, v);
  return v;
}
}  // namespace

TEST(curves_de_casteljau, matches_the_bernstein_definition) {
  for (int trial = 0; trial < 300; ++trial) {
    const int n = curve_testing::uniform_int(0, 20);
    const CurveRows<double> p = random_points(n + 1, curve_testing::uniform_int(1, 4));
    const CurveVector<double> u = samples(10, 0, 1);
    const CurveRows<double> v = eval(p, u);
    for (Eigen::Index k = 0; k < u.size(); ++k)
      EXPECT_LT((v.row(k) - bernstein_sum(p, u[k])).cwiseAbs().maxCoeff(), 1e-13) << n;
  }
}

TEST(curves_de_casteljau, split_halves_retrace_the_curve) {
  for (int trial = 0; trial < 200; ++trial) {
    const int n = curve_testing::uniform_int(1, 15);
    const CurveRows<double> p = random_points(n + 1, 3);
    const double u = uniform(0.05, 0.95);
    CurveRows<double> left, right;
    de_casteljau_split<double>(p, u, left, right);
    ASSERT_EQ(left.rows(), n + 1);
    ASSERT_EQ(right.rows(), n + 1);
    const CurveVector<double> v = samples(10, 0, 1);
    const CurveRows<double> l = eval(left, v), r = eval(right, v);
    const CurveRows<double> on_left = eval(p, u * v), on_right = eval(p, (u + (1 - u) * v.array()).matrix());
    EXPECT_LT((l - on_left).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT((r - on_right).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT((left.row(n) - right.row(0)).cwiseAbs().maxCoeff(), 0.0 + 1e-300);  // shared apex
    EXPECT_LT((left.row(0) - p.row(0)).cwiseAbs().maxCoeff(), 1e-300);
    EXPECT_LT((right.row(n) - p.row(n)).cwiseAbs().maxCoeff(), 1e-300);
  }
}

TEST(curves_de_casteljau, rejects_bad_input) {
  CurveRows<double> p = random_points(4, 2), v(1, 2), left, right;
  CurveVector<double> u = CurveVector<double>::Constant(1, 0.3);
  EXPECT_THROW(de_casteljau<double>(CurveRows<double>(0, 2), u, v), invalid_input);
  EXPECT_THROW(de_casteljau<double>(random_points(bezier_max_degree + 2, 2), u, v), invalid_input);
  CurveRows<double> wrong(1, 3);
  EXPECT_THROW(de_casteljau<double>(p, u, wrong), invalid_input);
  EXPECT_THROW(de_casteljau_split<double>(p, NAN, left, right), invalid_input);
  u[0] = INFINITY;
  EXPECT_THROW(de_casteljau<double>(p, u, v), invalid_input);
  p(0, 0) = NAN;
  EXPECT_THROW(de_casteljau_split<double>(p, 0.5, left, right), invalid_input);
}
