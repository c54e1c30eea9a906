// hermite_fit against closed forms: a cubic (one per channel) is reproduced
// exactly on several segments, with and without smoothing; the plain least-squares
// residual is orthogonal to every basis function of the spline space; the solution
// equals a dense Householder QR solve of the same problem (design matrix built here
// from the Hermite polynomials' power-basis coefficients); two knots on consecutive
// samples are still solved; bad input.
#include "marionette/motion/hermite_fit.h"

#include <gtest/gtest.h>

#include <Eigen/QR>
#include <cmath>
#include <limits>
#include <random>

#include "marionette/error.h"
#include "marionette/motion/hermite_evaluate.h"

namespace {

using marionette::hermite_evaluate;
using marionette::hermite_fit;
using marionette::invalid_input;
using Matrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

Eigen::VectorXd frames(int first, int last) {
  return Eigen::VectorXd::LinSpaced(last - first + 1, first, last);
}

// Channel c is the cubic a0 + a1 t + a2 t^2 + a3 t^3 with coefficients row c of P.
Matrix cubics(const Eigen::VectorXd& t, const Matrix& P) {
  Matrix Y(t.size(), P.rows());
  for (Eigen::Index r = 0; r < t.size(); ++r)
    for (Eigen::Index c = 0; c < P.rows(); ++c)
      Y(r, c) = P(c, 0) + t(r) * (P(c, 1) + t(r) * (P(c, 2) + t(r) * P(c, 3)));
  return Y;
}

// The dense design matrix of the Hermite basis, from the power-basis forms
// H00 = 1 - 3u^2 + 2u^3, H10 = u - 2u^2 + u^3, H01 = 3u^2 - 2u^3, H11 = -u^2 + u^3.
Eigen::MatrixXd dense_design(const Eigen::VectorXd& t, const Eigen::VectorXd& k) {
  const Eigen::Index K = k.size();
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(t.size(), 2 * K);
  for (Eigen::Index r = 0; r < t.size(); ++r) {
    Eigen::Index i = 0;
    while (i + 2 < K && t(r) >= k(i + 1)) ++i;
    const double h = k(i + 1) - k(i), u = (t(r) - k(i)) / h;
    A(r, 2 * i) = 1 - 3 * u * u + 2 * u * u * u;
    A(r, 2 * i + 1) = h * (u - 2 * u * u + u * u * u);
    A(r, 2 * i + 2) = 3 * u * u - 2 * u * u * u;
    A(r, 2 * i + 3) = h * (-u * u + u * u * u);
  }
  return A;
}

TEST(HermiteFit, ReproducesCubicsExactly) {
  const Eigen::VectorXd t = frames(0, 120);
  Eigen::VectorXd knots(5);
  knots << 0, 7, 40, 41, 120;  // uneven, one segment without interior samples
  Matrix P(3, 4);
  P << 1, -0.5, 0.02, -1e-4, -3, 0.1, 0, 2e-5, 0.25, 0, -0.001, 0;
  const Matrix Y = cubics(t, P);
  for (double smoothing : {0.0, 1e-6, 1.0}) {
    Matrix values, slopes;
    hermite_fit(t, Y, knots, smoothing, values, slopes);
    for (Eigen::Index i = 0; i < knots.size(); ++i)
      for (Eigen::Index c = 0; c < P.rows(); ++c) {
        const double x = knots(i);
        const double y = P(c, 0) + x * (P(c, 1) + x * (P(c, 2) + x * P(c, 3)));
        const double dy = P(c, 1) + x * (2 * P(c, 2) + 3 * x * P(c, 3));
        EXPECT_NEAR(values(i, c), y, 1e-8 * (1 + std::abs(y))) << "smoothing " << smoothing;
        EXPECT_NEAR(slopes(i, c), dy, 1e-8 * (1 + std::abs(dy))) << "smoothing " << smoothing;
      }
  }
}

TEST(HermiteFit, ResidualIsOrthogonalToTheSplineSpace) {
  std::mt19937 gen(3);
  std::normal_distribution<double> g;
  const Eigen::VectorXd t = frames(10, 209);
  Eigen::VectorXd knots(6);
  knots << 10, 30, 75, 100, 160, 209;
  Matrix Y(t.size(), 4);
  for (Eigen::Index r = 0; r < t.size(); ++r)
    for (Eigen::Index c = 0; c < 4; ++c) Y(r, c) = std::sin(0.05 * (c + 1) * t(r)) + 0.1 * g(gen);
  Matrix values, slopes, fitted;
  hermite_fit(t, Y, knots, 0.0, values, slopes);
  hermite_evaluate(knots, values, slopes, t, fitted);
  const Matrix residual = fitted - Y;
  const Eigen::MatrixXd A = dense_design(t, knots);
  const Eigen::MatrixXd normal = A.transpose() * residual;
  EXPECT_LT(normal.cwiseAbs().maxCoeff(), 1e-9 * A.norm() * Y.norm());
  // and the fit beats every nearby curve of the space (a strict minimum)
  Matrix v2 = values;
  v2(2, 1) += 1e-3;
  Matrix other;
  hermite_evaluate(knots, v2, slopes, t, other);
  EXPECT_GT((other - Y).col(1).squaredNorm(), residual.col(1).squaredNorm());
}

TEST(HermiteFit, EqualsADenseQrSolve) {
  std::mt19937 gen(11);
  std::uniform_real_distribution<double> u(-1, 1);
  const Eigen::VectorXd t = frames(0, 299);
  Eigen::VectorXd knots(8);
  knots << 0, 12, 50, 51, 90, 180, 250, 299;
  Matrix Y(t.size(), 7);
  for (Eigen::Index r = 0; r < t.size(); ++r)
    for (Eigen::Index c = 0; c < Y.cols(); ++c) Y(r, c) = std::cos(0.03 * c * t(r)) * (1 + c) + 0.2 * u(gen);
  Matrix values, slopes;
  hermite_fit(t, Y, knots, 0.0, values, slopes);
  const Eigen::MatrixXd A = dense_design(t, knots);
  const Eigen::MatrixXd x = A.householderQr().solve(Eigen::MatrixXd(Y));
  for (Eigen::Index i = 0; i < knots.size(); ++i)
    for (Eigen::Index c = 0; c < Y.cols(); ++c) {
      EXPECT_NEAR(values(i, c), x(2 * i, c), 1e-8);
      EXPECT_NEAR(slopes(i, c), x(2 * i + 1, c), 1e-8);
    }
}

TEST(HermiteFit, ManyChannelsInParallelMatchOneAtATime) {
  const Eigen::VectorXd t = frames(0, 2999);
  Eigen::VectorXd knots = Eigen::VectorXd::LinSpaced(31, 0, 2999);
  Matrix Y(t.size(), 64);
  for (Eigen::Index r = 0; r < t.size(); ++r)
    for (Eigen::Index c = 0; c < Y.cols(); ++c) Y(r, c) = std::sin(0.002 * (c + 3) * t(r) + c);
  Matrix values, slopes;
  hermite_fit(t, Y, knots, 1e-6, values, slopes);
  for (Eigen::Index c : {0, 17, 63}) {
    Matrix v1, s1;
    hermite_fit(t, Y.col(c), knots, 1e-6, v1, s1);
    EXPECT_LT((v1.col(0) - values.col(c)).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT((s1.col(0) - slopes.col(c)).cwiseAbs().maxCoeff(), 1e-12);
  }
}

TEST(HermiteFit, KnotsOnConsecutiveSamplesAreSolved) {
  // Every segment has only its two end samples: the values interpolate them and
  // the smoothing fixes the slopes (C2 with not-a-knot ends: y = t^2 exactly).
  const Eigen::VectorXd t = frames(0, 5);
  Matrix Y(6, 1);
  Y << 0, 1, 4, 9, 16, 25;
  Matrix values, slopes;
  hermite_fit(t, Y, t, 1e-6, values, slopes);
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(values(i, 0), Y(i, 0), 1e-6);
  EXPECT_TRUE(slopes.allFinite());
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(slopes(i, 0), 2.0 * i, 1e-6);
}

TEST(HermiteFit, RejectsBadInput) {
  const Eigen::VectorXd t = frames(0, 9);
  Matrix Y = Matrix::Ones(10, 2), values, slopes;
  Eigen::VectorXd k(2);
  k << 0, 9;
  Eigen::VectorXd one(1);
  one << 0;
  EXPECT_THROW(hermite_fit(t, Y, one, 0, values, slopes), invalid_input);
  Eigen::VectorXd down(3);
  down << 0, 5, 5;
  EXPECT_THROW(hermite_fit(t, Y, down, 0, values, slopes), invalid_input);
  Eigen::VectorXd narrow(2);
  narrow << 1, 9;
  EXPECT_THROW(hermite_fit(t, Y, narrow, 0, values, slopes), invalid_input);
  EXPECT_THROW(hermite_fit(t, Y, k, -1, values, slopes), invalid_input);
  EXPECT_THROW(hermite_fit(t, Y, k, std::nan(""), values, slopes), invalid_input);
  EXPECT_THROW(hermite_fit(t, Matrix::Ones(9, 2), k, 0, values, slopes), invalid_input);
  Y(4, 1) = std::numeric_limits<double>::infinity();
  EXPECT_THROW(hermite_fit(t, Y, k, 0, values, slopes), invalid_input);
}

}  // namespace
