// dtw_align: a motion against itself pairs the diagonal at zero cost; a closed
// form (one pose against three); the least cost against every monotone path
// enumerated by recursion on small random motions; a motion re-timed by a known
// monotone curve is aligned back within one frame; bad input.
#include "marionette/motion/dtw_align.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <random>

#include "marionette/error.h"

namespace {

using marionette::dtw_align;
using marionette::invalid_input;
using Matrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using Path = Eigen::Matrix<int, Eigen::Dynamic, 2, Eigen::RowMajor>;

// A smooth, non-repeating curve in 3-d, the "pose" at time s.
Eigen::RowVector3d pose(double s) { return {std::sin(s / 9.0), std::cos(s / 14.0), s / 40.0}; }

TEST(DtwAlign, ItselfIsTheDiagonal) {
  Matrix A(50, 3);
  for (int i = 0; i < 50; ++i) A.row(i) = pose(i);
  Path path;
  Eigen::VectorXd tau;
  double cost;
  dtw_align(A, A, path, tau, cost);
  EXPECT_EQ(cost, 0);
  ASSERT_EQ(path.rows(), 50);
  for (int i = 0; i < 50; ++i) {
    EXPECT_EQ(path(i, 0), i);
    EXPECT_EQ(path(i, 1), i);
    EXPECT_EQ(tau(i), i);
  }
}

TEST(DtwAlign, OnePoseAgainstThree) {
  Matrix A(1, 1), B(3, 1);
  A << 0;
  B << 0, 1, 2;
  Path path;
  Eigen::VectorXd tau;
  double cost;
  dtw_align(A, B, path, tau, cost);
  EXPECT_NEAR(cost, 3, 1e-12);
  ASSERT_EQ(path.rows(), 3);
  EXPECT_EQ(path(2, 1), 2);
  EXPECT_NEAR(tau(0), 1, 1e-12);
}

TEST(DtwAlign, LeastCostOverEveryMonotonePath) {
  std::mt19937 gen(5);
  std::normal_distribution<double> normal;
  for (int trial = 0; trial < 20; ++trial) {
    const int n = 2 + trial % 4, m = 1 + (trial * 7) % 5, D = 2;
    Matrix A(n, D), B(m, D);
    for (int k = 0; k < A.size(); ++k) A.data()[k] = normal(gen);
    for (int k = 0; k < B.size(); ++k) B.data()[k] = normal(gen);
    std::function<double(int, int)> best = [&](int i, int j) -> double {  // every path into (i, j)
      const double d = (A.row(i) - B.row(j)).norm();
      if (i == 0 && j == 0) return d;
      double b = std::numeric_limits<double>::infinity();
      if (i > 0) b = std::min(b, best(i - 1, j));
      if (j > 0) b = std::min(b, best(i, j - 1));
      if (i > 0 && j > 0) b = std::min(b, best(i - 1, j - 1));
      return b + d;
    };
    Path path;
    Eigen::VectorXd tau;
    double cost;
    dtw_align(A, B, path, tau, cost);
    EXPECT_NEAR(cost, best(n - 1, m - 1), 1e-9);
    double along = 0;  // the path's own cost is the reported one, and its steps are allowed ones
    for (Eigen::Index k = 0; k < path.rows(); ++k) {
      along += (A.row(path(k, 0)) - B.row(path(k, 1))).norm();
      if (k) {
        const int di = path(k, 0) - path(k - 1, 0), dj = path(k, 1) - path(k - 1, 1);
        EXPECT_TRUE((di == 1 || di == 0) && (dj == 1 || dj == 0) && di + dj >= 1);
      }
    }
    EXPECT_NEAR(along, cost, 1e-9);
  }
}

TEST(DtwAlign, KnownRetimingIsRecoveredWithinAFrame) {
  const int n = 200, m = 260;
  const double pi = std::acos(-1.0);
  // B's frame j shows A's time sigma(j), sigma increasing (derivative >= 1 - 0.1 * 2 pi > 0.37)
  auto sigma = [&](double j) {
    const double u = j / (m - 1);
    return (n - 1) * (u + 0.1 * std::sin(2 * pi * u));
  };
  Matrix A(n, 3), B(m, 3);
  for (int i = 0; i < n; ++i) A.row(i) = pose(i);
  for (int j = 0; j < m; ++j) B.row(j) = pose(sigma(j));
  Path path;
  Eigen::VectorXd tau;
  double cost;
  dtw_align(A, B, path, tau, cost);
  double worst = 0;
  for (int i = 0; i < n; ++i) {
    double lo = 0, hi = m - 1;  // the true tau(i) = sigma^-1(i), by bisection
    for (int it = 0; it < 80; ++it) {
      const double mid = 0.5 * (lo + hi);
      (sigma(mid) < i ? lo : hi) = mid;
    }
    worst = std::max(worst, std::abs(tau(i) - lo));
    if (i) EXPECT_GE(tau(i), tau(i - 1));
  }
  EXPECT_LE(worst, 1.0) << "worst |tau - true tau| " << worst;
}

TEST(DtwAlign, BadInput) {
  Matrix A(3, 2), B(4, 3), E(0, 2);
  A.setZero();
  B.setZero();
  Path path;
  Eigen::VectorXd tau;
  double cost;
  EXPECT_THROW(dtw_align(A, B, path, tau, cost), invalid_input);
  EXPECT_THROW(dtw_align(E, A, path, tau, cost), invalid_input);
  A(1, 1) = std::nan("");
  EXPECT_THROW(dtw_align(A, A, path, tau, cost), invalid_input);
}

}  // namespace
