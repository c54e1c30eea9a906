#include "marionette/math/bezier.h"

#include <gtest/gtest.h>

#include <cmath>

#include "curve_testing.h"
#include "marionette/error.h"
#include "marionette/math/de_casteljau.h"

using namespace marionette;
using curve_testing::random_points;
using curve_testing::samples;

TEST(curves_bezier, cubic_matches_the_matrix_form_of_the_notes_and_de_casteljau) {
  Eigen::Matrix4d M;  // course notes, Bezier "Matrix Form"
  M << 1, -3, 3, -1, 0, 3, -6, 3, 0, 0, 3, -3, 0, 0, 0, 1;
  for (int trial = 0; trial < 200; ++trial) {
    const auto d = curve_testing::uniform_int(1, 4);
    const CurveRows<double> p = random_points(4, d, 10);
    const CurveVector<double> u = samples(16, 0, 1);
    const CurveRows<double> got = curve_testing::bezier_at(p, u);
    CurveRows<double> dc(u.size(), d);
    de_casteljau<double>(p, u, dc);
    for (Eigen::Index k = 0; k < u.size(); ++k) {
      const Eigen::Vector4d powers(1, u[k], u[k] * u[k], u[k] * u[k] * u[k]);
      const Eigen::RowVectorXd want = (p.transpose() * M * powers).transpose();
      EXPECT_LT((got.row(k) - want).cwiseAbs().maxCoeff(), 1e-12);
      EXPECT_LT((got.row(k) - dc.row(k)).cwiseAbs().maxCoeff(), 1e-12);
    }
  }
}

TEST(curves_bezier, interpolates_its_end_points) {
  for (int n = 0; n <= bezier_max_degree; ++n) {
    const CurveRows<double> p = random_points(n + 1, 3);
    const CurveRows<double> v = curve_testing::bezier_at(p, CurveVector<double>::LinSpaced(2, 0, 1));
    EXPECT_LT((v.row(0) - p.row(0)).cwiseAbs().maxCoeff(), 1e-15);
    EXPECT_LT((v.row(1) - p.row(n)).cwiseAbs().maxCoeff(), 1e-15);
  }
}

TEST(curves_bezier, linear_precision_equally_spaced_control_points_trace_the_line) {
  for (int trial = 0; trial < 100; ++trial) {
    const int n = curve_testing::uniform_int(1, 30);
    const CurveRows<double> ends = random_points(2, 3);
    CurveRows<double> p(n + 1, 3);
    for (int i = 0; i <= n; ++i) p.row(i) = ends.row(0) + (double(i) / n) * (ends.row(1) - ends.row(0));
    const CurveVector<double> u = samples(20, 0, 1);
    const CurveRows<double> v = curve_testing::bezier_at(p, u);
    for (Eigen::Index k = 0; k < u.size(); ++k)
      EXPECT_LT((v.row(k) - (ends.row(0) + u[k] * (ends.row(1) - ends.row(0)))).cwiseAbs().maxCoeff(), 1e-13);
  }
}

TEST(curves_bezier, degree_25_matches_long_double_de_casteljau) {
  double worst = 0;
  for (int trial = 0; trial < 100; ++trial) {
    const CurveRows<double> p = random_points(26, 2, 100);
    const CurveVector<double> u = samples(50, 0, 1);
    const CurveRows<double> got = curve_testing::bezier_at(p, u);
    const CurveRows<long double> pl = p.cast<long double>();
    const CurveVector<long double> ul = u.cast<long double>();
    CurveRows<long double> want(u.size(), 2);
    de_casteljau<long double>(pl, ul, want);
    worst = std::max(worst, static_cast<double>((got.cast<long double>() - want).cwiseAbs().maxCoeff()));
  }
  EXPECT_LT(worst, 1e-12 * 100);  // relative to the coordinate scale 100
}

TEST(curves_bezier, float_is_close_to_double) {
  const CurveRows<double> p = random_points(8, 3);
  const CurveVector<double> u = samples(100, 0, 1);
  CurveRows<float> vf(u.size(), 3);
  bezier<float>(p.cast<float>(), u.cast<float>(), vf);
  EXPECT_LT((vf.cast<double>() - curve_testing::bezier_at(p, u)).cwiseAbs().maxCoeff(), 1e-5);
}

TEST(curves_bezier, rejects_bad_input) {
  CurveRows<double> p = random_points(4, 3), v(1, 3);
  CurveVector<double> u(1);
  u << 0.5;
  EXPECT_THROW(bezier<double>(CurveRows<double>(0, 3), u, v), invalid_input);
  EXPECT_THROW(bezier<double>(random_points(bezier_max_degree + 2, 3), u, v), invalid_input);
  CurveRows<double> wrong(2, 3);
  EXPECT_THROW(bezier<double>(p, u, wrong), invalid_input);
  u[0] = NAN;
  EXPECT_THROW(bezier<double>(p, u, v), invalid_input);
  u[0] = 0.5;
  p(2, 1) = NAN;
  EXPECT_THROW(bezier<double>(p, u, v), invalid_input);
}
