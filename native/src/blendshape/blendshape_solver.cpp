#include "marionette/blendshape/blendshape_solver.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "marionette/error.h"
#include "marionette/parallel.h"

namespace marionette {
namespace {

void require_nonnegative(double x, const char* name) {
  require(std::isfinite(x) && x >= 0,
          std::string("BlendshapeSolver: ") + name + " must be finite and >= 0, got " + std::to_string(x));
}

// Each variable lives on one piece of its range: [max(lo, 0), hi] (sign +1) or
// [lo, min(hi, 0)] (sign -1); the L1 term is c * sign * w on that piece.
// Without an L1 term (split false) the piece is the whole range.
enum State : unsigned char { kFree, kAtLow, kAtHigh };

struct Piece {
  double a, b;
  int sign;
};

Piece piece(double lo, double hi, int sign, bool split) {
  if (!split || lo >= 0) return {lo, hi, +1};
  if (hi <= 0) return {lo, hi, -1};
  return sign > 0 ? Piece{0, hi, +1} : Piece{lo, 0, -1};
}

}  // namespace

BlendshapeSolver::BlendshapeSolver(const Eigen::Ref<const RowMatrix>& B, const Eigen::Ref<const Eigen::VectorXd>& lo,
                                   const Eigen::Ref<const Eigen::VectorXd>& hi, double lambda, double mu, double l1)
    : lambda_(lambda), mu_(mu), l1_(l1) {
  const Eigen::Index K = B.cols();
  require(K >= 1 && B.rows() >= 1, "BlendshapeSolver: B must have at least one row and one column, got " +
                                       std::to_string(B.rows()) + " by " + std::to_string(K));
  require(lo.size() == K && hi.size() == K, "BlendshapeSolver: expected " + std::to_string(K) +
                                                " bounds, got lo " + std::to_string(lo.size()) + " and hi " +
                                                std::to_string(hi.size()));
  require(lo.allFinite() && hi.allFinite(), "BlendshapeSolver: bounds must be finite");
  for (Eigen::Index i = 0; i < K; ++i)
    require(lo[i] <= hi[i], "BlendshapeSolver: key " + std::to_string(i) + " has lo " + std::to_string(lo[i]) +
                                " > hi " + std::to_string(hi[i]));
  require_nonnegative(lambda, "lambda");
  require_nonnegative(mu, "mu");
  require_nonnegative(l1, "l1");
  require(B.allFinite(), "BlendshapeSolver: B contains NaN or infinite values");
  B_ = B;
  lo_ = lo;
  hi_ = hi;
  // The #M #K^2 part, once per problem (Eigen's blocked product).
  BtB_ = Eigen::MatrixXd::Zero(K, K);
  BtB_.selfadjointView<Eigen::Lower>().rankUpdate(B_.transpose());
  BtB_ = BtB_.selfadjointView<Eigen::Lower>();
  // The smallest ridge (from 1e-14 of the mean diagonal up) that lets a
  // rank-deficient B^T B factorise; full-rank problems keep 1e-14.
  const double mean_diagonal = std::max(BtB_.trace() / double(K), 1e-300);
  for (double ridge = 1e-14; ridge <= 1e-6; ridge *= 100) {
    H_ = BtB_;
    H_.diagonal().array() += lambda + mu + ridge * mean_diagonal;
    full_.compute(H_);
    if (full_.info() == Eigen::Success) break;
  }
  require(full_.info() == Eigen::Success, "BlendshapeSolver: B^T B + (lambda + mu) I could not be factorised");
}

Eigen::VectorXd BlendshapeSolver::transpose_times(const Eigen::Ref<const Eigen::VectorXd>& d) const {
  const Eigen::Index m = B_.rows(), K = B_.cols();
  if (m * K < (1 << 20)) return B_.transpose() * d;
  // B is row-major: each of a few blocks of rows is summed on its own, then the blocks are added.
  constexpr Eigen::Index blocks = 8;
  Eigen::MatrixXd parts = Eigen::MatrixXd::Zero(K, blocks);
  parallel_for(blocks, 2, [&](Eigen::Index t) {
    const Eigen::Index a = m * t / blocks, b = m * (t + 1) / blocks;
    parts.col(t).noalias() = B_.middleRows(a, b - a).transpose() * d.segment(a, b - a);
  }, 1);
  return parts.rowwise().sum();
}

BlendshapeFit BlendshapeSolver::solve(const Eigen::Ref<const Eigen::VectorXd>& d,
                                      const Eigen::Ref<const Eigen::VectorXd>& w_prev) const {
  require(d.size() == B_.rows(), "BlendshapeSolver.solve: expected d of size " + std::to_string(B_.rows()) +
                                     ", got " + std::to_string(d.size()));
  require(w_prev.size() == 0 || w_prev.size() == keys(), "BlendshapeSolver.solve: expected w_prev of size " +
                                                             std::to_string(keys()) + " or none, got " +
                                                             std::to_string(w_prev.size()));
  require(d.allFinite() && w_prev.allFinite(), "BlendshapeSolver.solve: contains NaN or infinite values");
  const Eigen::VectorXd wp = w_prev.size() ? Eigen::VectorXd(w_prev) : Eigen::VectorXd::Zero(keys());
  return solve_normal(transpose_times(d), d.squaredNorm(), wp);
}

BlendshapeFit BlendshapeSolver::solve_normal(const Eigen::VectorXd& Btd, double dtd,
                                             const Eigen::VectorXd& wp) const {
  const Eigen::Index K = keys();
  require(Btd.size() == K && wp.size() == K, "BlendshapeSolver.solve_normal: expected vectors of size " +
                                                 std::to_string(K));
  const double c = l1_ / 2;
  const Eigen::VectorXd g = Btd + mu_ * wp;

  // Start from the previous weights, clamped; variables on a bound start fixed there.
  Eigen::VectorXd w = wp.cwiseMax(lo_).cwiseMin(hi_);
  std::vector<Piece> P(K);
  std::vector<State> state(K);
  for (Eigen::Index i = 0; i < K; ++i) {
    P[i] = piece(lo_[i], hi_[i], w[i] < 0 ? -1 : +1, c > 0);
    state[i] = w[i] == P[i].a ? kAtLow : w[i] == P[i].b ? kAtHigh : kFree;
  }
  const double gscale = g.cwiseAbs().maxCoeff() + c, hscale = H_.diagonal().maxCoeff();

  BlendshapeFit fit;
  const int cap = 10 * static_cast<int>(K) + 100;
  std::vector<Eigen::Index> F;
  Eigen::VectorXd sign(K);
  while (true) {
    if (++fit.iterations > cap) {
      fit.converged = false;
      break;
    }
    F.clear();
    for (Eigen::Index i = 0; i < K; ++i) {
      if (state[i] == kFree) F.push_back(i);
      sign[i] = P[i].sign;
    }
    if (!F.empty()) {
      // Minimise over the free variables with the others where they are:
      // H_FF x = g_F - c sign_F - H_FX w_X.
      Eigen::VectorXd fixed = w;
      for (Eigen::Index i : F) fixed[i] = 0;
      const Eigen::VectorXd r = g - c * sign - H_ * fixed;
      const Eigen::Index n = static_cast<Eigen::Index>(F.size());
      Eigen::VectorXd x;
      if (n == K) {
        x = full_.solve(r);
      } else {
        Eigen::MatrixXd Hf(n, n);
        Eigen::VectorXd rf(n);
        for (Eigen::Index p = 0; p < n; ++p) {
          rf[p] = r[F[p]];
          for (Eigen::Index q = 0; q < n; ++q) Hf(p, q) = H_(F[p], F[q]);
        }
        Eigen::LLT<Eigen::MatrixXd> llt(Hf);
        // A principal block of a positive definite H is positive definite; LDLT only guards round-off.
        x = llt.info() == Eigen::Success ? Eigen::VectorXd(llt.solve(rf)) : Eigen::VectorXd(Hf.ldlt().solve(rf));
      }
      // Step towards it until the first bound.
      double alpha = 1;
      Eigen::Index block = -1;
      State block_state = kFree;
      for (Eigen::Index p = 0; p < n; ++p) {
        const Eigen::Index i = F[p];
        const double step = x[p] - w[i];
        if (x[p] < P[i].a && step < 0) {
          const double t = (P[i].a - w[i]) / step;
          if (t < alpha) alpha = t, block = i, block_state = kAtLow;
        } else if (x[p] > P[i].b && step > 0) {
          const double t = (P[i].b - w[i]) / step;
          if (t < alpha) alpha = t, block = i, block_state = kAtHigh;
        }
      }
      for (Eigen::Index p = 0; p < n; ++p) w[F[p]] += alpha * (x[p] - w[F[p]]);
      if (block >= 0) {
        w[block] = block_state == kAtLow ? P[block].a : P[block].b;
        state[block] = block_state;
        continue;
      }
      for (Eigen::Index i : F) w[i] = std::min(std::max(w[i], P[i].a), P[i].b);
    }
    // At the minimiser for this working set: release the fixed variable whose
    // multiplier is most wrong, or stop.
    const Eigen::VectorXd grad = H_ * w - g;  // smooth part of the gradient
    Eigen::Index best = -1;
    // Multipliers below round-off of H w and g count as zero.
    double worst = 1e-11 * (gscale + hscale * (1 + w.cwiseAbs().maxCoeff()));
    int best_sign = 0;
    for (Eigen::Index i = 0; i < K; ++i) {
      if (state[i] == kFree) continue;
      const Piece& p = P[i];
      const double along = grad[i] + c * p.sign;  // derivative within the piece
      const bool roomy = p.a < p.b;
      double v = 0;
      int s = p.sign;
      if (state[i] == kAtLow) {
        if (roomy && -along > v) v = -along;
        if (p.a == 0 && p.sign > 0 && lo_[i] < 0 && grad[i] - c > v) v = grad[i] - c, s = -1;
      } else {
        if (roomy && along > v) v = along;
        if (p.b == 0 && p.sign < 0 && hi_[i] > 0 && -(grad[i] + c) > v) v = -(grad[i] + c), s = +1;
      }
      if (v > worst) worst = v, best = i, best_sign = s;
    }
    if (best < 0) break;
    P[best] = piece(lo_[best], hi_[best], best_sign, c > 0);
    state[best] = kFree;
  }
  fit.weights = w;
  const double quad = w.dot(BtB_ * w) - 2 * w.dot(Btd) + dtd;
  fit.residual = std::sqrt(std::max(quad, 0.0));
  fit.objective = std::max(quad, 0.0) + lambda_ * w.squaredNorm() + mu_ * (w - wp).squaredNorm() +
                  l1_ * w.cwiseAbs().sum();
  return fit;
}

double BlendshapeSolver::objective(const Eigen::Ref<const Eigen::VectorXd>& w, const Eigen::Ref<const Eigen::VectorXd>& d,
                                   const Eigen::Ref<const Eigen::VectorXd>& w_prev) const {
  require(w.size() == keys() && d.size() == rows() && (w_prev.size() == 0 || w_prev.size() == keys()),
          "BlendshapeSolver.objective: wrong sizes");
  const double prev = w_prev.size() ? (w - w_prev).squaredNorm() : w.squaredNorm();
  return (B_ * w - d).squaredNorm() + lambda_ * w.squaredNorm() + mu_ * prev + l1_ * w.cwiseAbs().sum();
}

}  // namespace marionette
