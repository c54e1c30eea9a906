#include "marionette/math/cubic_basis.h"

#include <gtest/gtest.h>

#include "curve_testing.h"
#include "marionette/error.h"

using namespace marionette;
using curve_testing::random_points;

namespace {
const CubicBasis kAll[] = {CubicBasis::monomial, CubicBasis::bezier, CubicBasis::hermite, CubicBasis::bspline};

CurveRows<double> convert(const CurveRows<double>& g, CubicBasis from, CubicBasis to) {
  CurveRows<double> out;
  convert_cubic_basis<double>(g, from, to, out);
  return out;
}

// f(u) = G^T M [1 u u^2 u^3]^T for one 4 by d geometry block.
Eigen::RowVectorXd eval(const CurveRows<double>& g, CubicBasis basis, double u) {
  const Eigen::Vector4d powers(1, u, u * u, u * u * u);
  return (g.transpose() * cubic_basis_matrix<double>(basis) * powers).transpose();
}
}  // namespace

TEST(curves_cubic_basis, hermite_matrix_is_the_basis_of_the_notes) {
  // h(u) = (1 - 3u^2 + 2u^3) p0 + (3u^2 - 2u^3) p1 + (u - 2u^2 + u^3) p0' + (-u^2 + u^3) p1'
  for (int trial = 0; trial < 100; ++trial) {
    const CurveRows<double> g = random_points(4, 3);
    const double u = curve_testing::uniform(0, 1), u2 = u * u, u3 = u2 * u;
    const Eigen::RowVectorXd want = (1 - 3 * u2 + 2 * u3) * g.row(0) + (3 * u2 - 2 * u3) * g.row(1) +
                                    (u - 2 * u2 + u3) * g.row(2) + (-u2 + u3) * g.row(3);
    EXPECT_LT((eval(g, CubicBasis::hermite, u) - want).cwiseAbs().maxCoeff(), 1e-14);
  }
}

TEST(curves_cubic_basis, bspline_matrix_is_the_uniform_cubic_basis) {
  // N0 = (1-u)^3/6, N1 = (3u^3 - 6u^2 + 4)/6, N2 = (-3u^3 + 3u^2 + 3u + 1)/6, N3 = u^3/6.
  for (int trial = 0; trial < 100; ++trial) {
    const CurveRows<double> g = random_points(4, 2);
    const double u = curve_testing::uniform(0, 1), u2 = u * u, u3 = u2 * u;
    const Eigen::RowVectorXd want = ((1 - u) * (1 - u) * (1 - u) * g.row(0) + (3 * u3 - 6 * u2 + 4) * g.row(1) +
                                     (-3 * u3 + 3 * u2 + 3 * u + 1) * g.row(2) + u3 * g.row(3)) /
                                    6.0;
    EXPECT_LT((eval(g, CubicBasis::bspline, u) - want).cwiseAbs().maxCoeff(), 1e-14);
  }
}

TEST(curves_cubic_basis, conversions_keep_the_curve_and_round_trip) {
  for (int trial = 0; trial < 100; ++trial) {
    const int S = curve_testing::uniform_int(1, 4);
    const CurveRows<double> g = random_points(4 * S, curve_testing::uniform_int(1, 4));
    for (CubicBasis from : kAll)
      for (CubicBasis to : kAll) {
        const CurveRows<double> h = convert(g, from, to);
        EXPECT_LT((convert(h, to, from) - g).cwiseAbs().maxCoeff(), 1e-12);
        for (int s = 0; s < S; ++s) {
          const double u = curve_testing::uniform(0, 1);
          EXPECT_LT((eval(h.middleRows(4 * s, 4), to, u) - eval(g.middleRows(4 * s, 4), from, u)).cwiseAbs().maxCoeff(),
                    1e-12);
        }
      }
  }
}

TEST(curves_cubic_basis, known_conversions) {
  const CurveRows<double> b = random_points(4, 3);
  // Bezier -> Hermite: p0 = b0, p1 = b3, p0' = 3 (b1 - b0), p1' = 3 (b3 - b2).
  const CurveRows<double> h = convert(b, CubicBasis::bezier, CubicBasis::hermite);
  EXPECT_LT((h.row(0) - b.row(0)).cwiseAbs().maxCoeff(), 1e-14);
  EXPECT_LT((h.row(1) - b.row(3)).cwiseAbs().maxCoeff(), 1e-14);
  EXPECT_LT((h.row(2) - 3 * (b.row(1) - b.row(0))).cwiseAbs().maxCoeff(), 1e-14);
  EXPECT_LT((h.row(3) - 3 * (b.row(3) - b.row(2))).cwiseAbs().maxCoeff(), 1e-14);
  // Uniform B-spline -> Bezier (Boehm): b0 = (c0 + 4c1 + c2)/6, b1 = (2c1 + c2)/3, b2 = (c1 + 2c2)/3, b3 = (c1 + 4c2 + c3)/6.
  const CurveRows<double> c = b;
  const CurveRows<double> z = convert(c, CubicBasis::bspline, CubicBasis::bezier);
  EXPECT_LT((z.row(0) - (c.row(0) + 4 * c.row(1) + c.row(2)) / 6).cwiseAbs().maxCoeff(), 1e-14);
  EXPECT_LT((z.row(1) - (2 * c.row(1) + c.row(2)) / 3).cwiseAbs().maxCoeff(), 1e-14);
  EXPECT_LT((z.row(2) - (c.row(1) + 2 * c.row(2)) / 3).cwiseAbs().maxCoeff(), 1e-14);
  EXPECT_LT((z.row(3) - (c.row(1) + 4 * c.row(2) + c.row(3)) / 6).cwiseAbs().maxCoeff(), 1e-14);
  // Bezier -> monomial: a0 = b0, a1 = 3(b1 - b0), a2 = 3(b2 - 2b1 + b0), a3 = b3 - 3b2 + 3b1 - b0 (the notes).
  const CurveRows<double> a = convert(b, CubicBasis::bezier, CubicBasis::monomial);
  EXPECT_LT((a.row(1) - 3 * (b.row(1) - b.row(0))).cwiseAbs().maxCoeff(), 1e-14);
  EXPECT_LT((a.row(2) - 3 * (b.row(2) - 2 * b.row(1) + b.row(0))).cwiseAbs().maxCoeff(), 1e-14);
  EXPECT_LT((a.row(3) - (b.row(3) - 3 * b.row(2) + 3 * b.row(1) - b.row(0))).cwiseAbs().maxCoeff(), 1e-14);
}

TEST(curves_cubic_basis, float_matches_double) {
  const CurveRows<double> g = random_points(8, 3);
  CurveRows<float> f;
  convert_cubic_basis<float>(g.cast<float>(), CubicBasis::hermite, CubicBasis::bspline, f);
  EXPECT_LT((f.cast<double>() - convert(g, CubicBasis::hermite, CubicBasis::bspline)).cwiseAbs().maxCoeff(), 1e-5);
}

TEST(curves_cubic_basis, rejects_bad_input) {
  CurveRows<double> out;
  EXPECT_THROW(convert_cubic_basis<double>(random_points(5, 3), CubicBasis::bezier, CubicBasis::hermite, out),
               invalid_input);
  EXPECT_THROW(convert_cubic_basis<double>(CurveRows<double>(0, 3), CubicBasis::bezier, CubicBasis::hermite, out),
               invalid_input);
  CurveRows<double> g = random_points(4, 3);
  g(3, 2) = NAN;
  EXPECT_THROW(convert_cubic_basis<double>(g, CubicBasis::bezier, CubicBasis::hermite, out), invalid_input);
}
