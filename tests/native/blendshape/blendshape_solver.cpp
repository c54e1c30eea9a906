// The bounded solver against independent references: the unconstrained
// optimum from a QR of the augmented least-squares system, the KKT conditions
// of the bounded (and L1) problem checked from B, d and the bounds alone,
// objective values from exact cyclic coordinate descent, recovery of
// generating weights, warm-start independence, near-singular bases; bad input.
#include "marionette/blendshape/blendshape_solver.h"

#include <gtest/gtest.h>

#include <Eigen/QR>
#include <cmath>
#include <limits>
#include <random>

#include "marionette/error.h"

namespace {

using marionette::BlendshapeFit;
using marionette::BlendshapeSolver;
using marionette::invalid_input;
using Matrix = BlendshapeSolver::RowMatrix;
using Eigen::VectorXd;

struct Problem {
  Matrix B;
  VectorXd lo, hi, d, w_prev;
  double lambda = 0, mu = 0, l1 = 0;
  BlendshapeSolver solver() const { return BlendshapeSolver(B, lo, hi, lambda, mu, l1); }
};

VectorXd uniform(std::mt19937& gen, Eigen::Index n, double a, double b) {
  std::uniform_real_distribution<double> u(a, b);
  VectorXd v(n);
  for (auto& x : v) x = u(gen);
  return v;
}

// B with singular values spread over `condition`, lo/hi of mixed kinds:
// [0, 1], [-1, 1], [-1, 0], a fixed [0.3, 0.3], and random.
Problem random_problem(std::mt19937& gen, Eigen::Index m, Eigen::Index K, double condition = 10) {
  Problem p;
  Eigen::HouseholderQR<Eigen::MatrixXd> qu(Eigen::MatrixXd::Random(m, K)), qv(Eigen::MatrixXd::Random(K, K));
  const Eigen::MatrixXd U = qu.householderQ() * Eigen::MatrixXd::Identity(m, K);
  const Eigen::MatrixXd V = qv.householderQ();
  VectorXd s(K);
  for (Eigen::Index i = 0; i < K; ++i) s[i] = std::pow(condition, -double(i) / std::max<Eigen::Index>(K - 1, 1));
  p.B = U * s.asDiagonal() * V.transpose();
  p.lo.resize(K);
  p.hi.resize(K);
  std::uniform_real_distribution<double> u(-1, 1);
  for (Eigen::Index i = 0; i < K; ++i) {
    switch (i % 5) {
      case 0: p.lo[i] = 0, p.hi[i] = 1; break;
      case 1: p.lo[i] = -1, p.hi[i] = 1; break;
      case 2: p.lo[i] = -1, p.hi[i] = 0; break;
      case 3: p.lo[i] = p.hi[i] = 0.3; break;
      default: {
        const double a = u(gen), b = u(gen);
        p.lo[i] = std::min(a, b), p.hi[i] = std::max(a, b);
      }
    }
  }
  p.d = p.B * uniform(gen, K, -2, 2) + 0.1 * uniform(gen, m, -1, 1);
  p.w_prev = uniform(gen, K, -0.5, 0.5);
  return p;
}

double objective(const Problem& p, const VectorXd& w) {
  return (p.B * w - p.d).squaredNorm() + p.lambda * w.squaredNorm() + p.mu * (w - p.w_prev).squaredNorm() +
         p.l1 * w.cwiseAbs().sum();
}

// Largest violation of the KKT conditions of the (halved) objective at w,
// from the problem data alone.
double kkt_violation(const Problem& p, const VectorXd& w) {
  const Eigen::MatrixXd H = p.B.transpose() * p.B +
                            (p.lambda + p.mu) * Eigen::MatrixXd::Identity(p.B.cols(), p.B.cols());
  const VectorXd grad = H * w - p.B.transpose() * p.d - p.mu * p.w_prev;
  const double c = p.l1 / 2;
  double worst = 0;
  for (Eigen::Index i = 0; i < w.size(); ++i) {
    const double lo = p.lo[i], hi = p.hi[i];
    EXPECT_GE(w[i], lo) << i;
    EXPECT_LE(w[i], hi) << i;
    if (lo == hi) continue;
    const bool at_lo = w[i] == lo, at_hi = w[i] == hi;
    // One-sided derivatives of the halved objective.
    const double up = grad[i] + c * (w[i] > 0 || (w[i] == 0 && true) ? 1 : -1);    // increasing w
    const double down = -(grad[i] + c * (w[i] < 0 || (w[i] == 0 && true) ? -1 : 1));  // decreasing w
    if (!at_hi) worst = std::max(worst, -up);    // moving up must not descend
    if (!at_lo) worst = std::max(worst, -down);  // moving down must not descend
  }
  return worst;
}

// Exact cyclic coordinate descent (soft-threshold, then clip): an independent
// reference for well-conditioned problems.
VectorXd coordinate_descent(const Problem& p, int sweeps) {
  const Eigen::MatrixXd H = p.B.transpose() * p.B +
                            (p.lambda + p.mu) * Eigen::MatrixXd::Identity(p.B.cols(), p.B.cols());
  const VectorXd g = p.B.transpose() * p.d + p.mu * p.w_prev;
  const double c = p.l1 / 2;
  VectorXd w = VectorXd::Zero(g.size()).cwiseMax(p.lo).cwiseMin(p.hi);
  for (int s = 0; s < sweeps; ++s)
    for (Eigen::Index i = 0; i < w.size(); ++i) {
      const double r = g[i] - H.row(i).dot(w) + H(i, i) * w[i];
      const double x = std::copysign(std::max(std::abs(r) - c, 0.0), r) / H(i, i);
      w[i] = std::min(std::max(x, p.lo[i]), p.hi[i]);
    }
  return w;
}

TEST(BlendshapeSolver, WideBoundsGiveTheAugmentedLeastSquaresOptimum) {
  std::mt19937 gen(21);
  for (int trial = 0; trial < 20; ++trial) {
    Problem p = random_problem(gen, 60, 9, trial < 10 ? 10 : 1e4);
    p.lo.setConstant(-1e6);
    p.hi.setConstant(1e6);
    p.lambda = trial % 3 ? 0.01 : 0, p.mu = trial % 2 ? 0.05 : 0;
    const Eigen::Index K = p.B.cols(), m = p.B.rows();
    Eigen::MatrixXd A(m + 2 * K, K);
    A << p.B, std::sqrt(p.lambda) * Eigen::MatrixXd::Identity(K, K), std::sqrt(p.mu) * Eigen::MatrixXd::Identity(K, K);
    VectorXd b(m + 2 * K);
    b << p.d, VectorXd::Zero(K), std::sqrt(p.mu) * p.w_prev;
    const VectorXd want = A.colPivHouseholderQr().solve(b);
    const BlendshapeFit fit = p.solver().solve(p.d, p.w_prev);
    EXPECT_TRUE(fit.converged);
    EXPECT_LE((fit.weights - want).norm(), 1e-6 * (1 + want.norm())) << trial;
    EXPECT_NEAR(fit.objective, objective(p, want), 1e-9 * (1 + objective(p, want))) << trial;
  }
}

TEST(BlendshapeSolver, BoundedSolutionsSatisfyKkt) {
  std::mt19937 gen(22);
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::Index K = 1 + trial % 40;
    Problem p = random_problem(gen, 3 * K + 20, K, trial % 4 == 3 ? 1e6 : 100);
    p.lambda = trial % 3 == 0 ? 0 : 0.01;
    p.mu = trial % 5 == 0 ? 0.1 : 0;
    p.l1 = trial % 2 ? 0.05 * (trial % 7) : 0;
    const BlendshapeFit fit = p.solver().solve(p.d, p.w_prev);
    EXPECT_TRUE(fit.converged) << trial;
    const double scale = 1 + p.d.norm() * p.B.norm();
    EXPECT_LE(kkt_violation(p, fit.weights), 1e-9 * scale) << trial;
  }
}

TEST(BlendshapeSolver, ObjectiveMatchesCoordinateDescent) {
  std::mt19937 gen(23);
  for (int trial = 0; trial < 40; ++trial) {
    Problem p = random_problem(gen, 40, 8, 3);
    p.lambda = 0.02 * (trial % 3), p.mu = 0.05 * (trial % 2), p.l1 = 0.1 * (trial % 4);
    const BlendshapeFit fit = p.solver().solve(p.d, p.w_prev);
    const VectorXd ref = coordinate_descent(p, 4000);
    EXPECT_NEAR(fit.objective, objective(p, ref), 1e-9 * (1 + objective(p, ref))) << trial;
    EXPECT_LE(fit.objective, objective(p, ref) + 1e-10) << trial;  // never worse than the reference
    EXPECT_LE((fit.weights - ref).cwiseAbs().maxCoeff(), 1e-6) << trial;
    EXPECT_NEAR(fit.objective, p.solver().objective(fit.weights, p.d, p.w_prev), 1e-9 * (1 + fit.objective));
    EXPECT_NEAR(fit.residual, (p.B * fit.weights - p.d).norm(), 1e-7 * (1 + p.d.norm()));
  }
}

TEST(BlendshapeSolver, RecoversGeneratingWeightsWithinBounds) {
  std::mt19937 gen(24);
  for (int trial = 0; trial < 30; ++trial) {
    Problem p = random_problem(gen, 300, 25, 50);
    const VectorXd truth = p.lo + (p.hi - p.lo).cwiseProduct(uniform(gen, 25, 0.05, 0.95));
    p.d = p.B * truth;
    const BlendshapeFit fit = p.solver().solve(p.d, VectorXd());
    EXPECT_LE((fit.weights - truth).cwiseAbs().maxCoeff(), 1e-8) << trial;
    EXPECT_LE(fit.residual, 1e-7 * p.d.norm()) << trial;
  }
}

TEST(BlendshapeSolver, OutOfBoundsWeightsGiveTheBoundedOptimumNotTheClamp) {
  std::mt19937 gen(25);
  int clamp_worse = 0;
  for (int trial = 0; trial < 30; ++trial) {
    Problem p = random_problem(gen, 50, 10, 5);
    p.lo.setZero();
    p.hi.setOnes();
    const VectorXd truth = uniform(gen, 10, -1, 2);  // some outside [0, 1]
    p.d = p.B * truth;
    const BlendshapeFit fit = p.solver().solve(p.d, VectorXd());
    const VectorXd clamped = truth.cwiseMax(0.0).cwiseMin(1.0);
    p.w_prev.setZero();
    EXPECT_LE(fit.objective, objective(p, clamped) + 1e-12) << trial;
    clamp_worse += objective(p, clamped) > fit.objective * (1 + 1e-6) + 1e-12;
    EXPECT_NEAR(fit.objective, objective(p, coordinate_descent(p, 4000)), 1e-9 * (1 + fit.objective)) << trial;
  }
  EXPECT_GT(clamp_worse, 20);  // clamping is in general not the bounded optimum
}

TEST(BlendshapeSolver, WarmStartDoesNotChangeTheOptimum) {
  std::mt19937 gen(26);
  for (int trial = 0; trial < 20; ++trial) {
    Problem p = random_problem(gen, 80, 15, 20);
    p.l1 = 0.1;
    const BlendshapeSolver solver = p.solver();  // mu = 0: w_prev is only where the search starts
    const BlendshapeFit a = solver.solve(p.d, VectorXd::Zero(15));
    const BlendshapeFit b = solver.solve(p.d, uniform(gen, 15, -3, 3));
    EXPECT_NEAR(a.objective, b.objective, 1e-10 * (1 + a.objective)) << trial;
    EXPECT_LE((a.weights - b.weights).cwiseAbs().maxCoeff(), 1e-7) << trial;
  }
}

TEST(BlendshapeSolver, DuplicateTargetsStillSolve) {
  std::mt19937 gen(27);
  Problem p = random_problem(gen, 40, 6, 5);
  p.B.col(5) = p.B.col(0);  // rank deficient, lambda = mu = 0
  p.lo.setZero();
  p.hi.setOnes();
  p.d = p.B * uniform(gen, 6, 0.1, 0.4);
  const BlendshapeFit fit = p.solver().solve(p.d, VectorXd());
  EXPECT_TRUE(fit.converged);
  EXPECT_LE(fit.residual, 1e-6 * p.d.norm());
  EXPECT_LE(kkt_violation(p, fit.weights), 1e-8 * (1 + p.d.norm()));
}

TEST(BlendshapeSolver, LargeL1GivesZeroWeights) {
  // With c >= |g_i| at w = 0 for every i, w = 0 satisfies the subgradient condition.
  std::mt19937 gen(28);
  Problem p = random_problem(gen, 30, 5, 3);
  p.lo.setConstant(-1);
  p.hi.setConstant(1);
  p.l1 = 2.01 * (p.B.transpose() * p.d).cwiseAbs().maxCoeff();
  EXPECT_EQ(p.solver().solve(p.d, VectorXd()).weights, VectorXd::Zero(5));
}

TEST(BlendshapeSolver, BadInputThrows) {
  std::mt19937 gen(29);
  const Problem p = random_problem(gen, 10, 3);
  const VectorXd lo = VectorXd::Zero(3), hi = VectorXd::Ones(3);
  const Matrix empty(10, 0);
  EXPECT_THROW(BlendshapeSolver(empty, VectorXd(), VectorXd()), invalid_input);
  EXPECT_THROW(BlendshapeSolver(p.B, lo.head(2), hi), invalid_input);
  EXPECT_THROW(BlendshapeSolver(p.B, hi, lo), invalid_input);
  EXPECT_THROW(BlendshapeSolver(p.B, lo, hi, -1), invalid_input);
  EXPECT_THROW(BlendshapeSolver(p.B, lo, hi, 0, std::numeric_limits<double>::quiet_NaN()), invalid_input);
  EXPECT_THROW(BlendshapeSolver(p.B, lo, hi, 0, 0, -0.1), invalid_input);
  Matrix bad = p.B;
  bad(3, 1) = std::numeric_limits<double>::infinity();
  EXPECT_THROW(BlendshapeSolver(bad, lo, hi), invalid_input);
  VectorXd lo_inf = lo;
  lo_inf[0] = -std::numeric_limits<double>::infinity();
  EXPECT_THROW(BlendshapeSolver(p.B, lo_inf, hi), invalid_input);
  const BlendshapeSolver s(p.B, lo, hi);
  EXPECT_THROW(s.solve(VectorXd::Zero(9)), invalid_input);
  EXPECT_THROW(s.solve(p.d, VectorXd::Zero(2)), invalid_input);
  VectorXd nan = p.d;
  nan[0] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(s.solve(nan), invalid_input);
}

// B is viewed, not copied (the binding keeps its array alive): objective() reads
// the caller's matrix itself.
TEST(BlendshapeSolver, ViewsBInsteadOfCopyingIt) {
  std::mt19937 gen(31);
  Problem p = random_problem(gen, 12, 3);
  const BlendshapeSolver s = p.solver();
  const VectorXd w = VectorXd::Constant(3, 0.5);
  EXPECT_NEAR(s.objective(w, p.d), (p.B * w - p.d).squaredNorm() + p.lambda * w.squaredNorm() + p.mu * w.squaredNorm() +
                                       p.l1 * w.cwiseAbs().sum(), 1e-9);
  p.B(0, 0) += 1.0;
  EXPECT_NEAR(s.objective(w, p.d), (p.B * w - p.d).squaredNorm() + p.lambda * w.squaredNorm() + p.mu * w.squaredNorm() +
                                       p.l1 * w.cwiseAbs().sum(), 1e-9);
}

}  // namespace
