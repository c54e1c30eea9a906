#include "marionette/math/bezier_matrix.h"

#include <gtest/gtest.h>

#include "curve_testing.h"
#include "marionette/error.h"
#include "marionette/math/bezier.h"

using namespace marionette;

TEST(curves_bezier_matrix, cubic_is_the_matrix_of_the_notes) {
  Eigen::Matrix4d want;
  want << 1, -3, 3, -1, 0, 3, -6, 3, 0, 0, 3, -3, 0, 0, 0, 1;
  CurveRows<double> M;
  bezier_matrix<double>(3, M);
  EXPECT_EQ((M - want).cwiseAbs().maxCoeff(), 0.0);
}

TEST(curves_bezier_matrix, monomial_form_equals_the_bernstein_sum) {
  for (int trial = 0; trial < 300; ++trial) {
    const int n = curve_testing::uniform_int(0, 10);
    CurveRows<double> M;
    bezier_matrix<double>(n, M);
    const CurveRows<double> p = curve_testing::random_points(n + 1, 3);
    const CurveVector<double> u = curve_testing::samples(10, 0, 1);
    CurveRows<double> v(u.size(), 3);
    bezier<double>(p, u, v);
    const Eigen::MatrixXd coeffs = M.transpose() * p;  // rows a_0..a_n
    for (Eigen::Index k = 0; k < u.size(); ++k) {
      Eigen::RowVectorXd horner = coeffs.row(n);
      for (int j = n - 1; j >= 0; --j) horner = horner * u[k] + coeffs.row(j);
      EXPECT_LT((horner - v.row(k)).cwiseAbs().maxCoeff(), 1e-12 * std::pow(3.0, n)) << n;
    }
  }
}

TEST(curves_bezier_matrix, columns_express_the_partition_of_unity) {
  // sum_i B_i^n = 1: the column sums are the monomial coefficients of 1.
  for (int n = 0; n <= bezier_max_degree; ++n) {
    CurveRows<double> M;
    bezier_matrix<double>(n, M);
    const Eigen::RowVectorXd sums = M.colwise().sum();
    EXPECT_EQ(sums[0], 1.0);
    // Integers below 2^53 up to n = 30 (entries <= 3^n): exact there.
    const double tol = n <= 30 ? 0.0 : 4e-16 * std::pow(3.0, n);
    for (int j = 1; j <= n; ++j) EXPECT_LE(std::abs(sums[j]), tol) << n << " " << j;
    EXPECT_EQ(M(n, n), 1.0);  // B_n^n = u^n
  }
}

TEST(curves_bezier_matrix, rejects_bad_degree) {
  CurveRows<double> M;
  EXPECT_THROW(bezier_matrix<double>(-1, M), invalid_input);
  EXPECT_THROW(bezier_matrix<double>(bezier_max_degree + 1, M), invalid_input);
}
