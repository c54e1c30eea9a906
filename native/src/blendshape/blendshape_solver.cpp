#include "marionette/blendshape/blendshape_solver.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "marionette/error.h"
#include "marionette/parallel.h"
#include "../first_nonfinite.h"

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


// The primal active-set iteration of solve_normal, one named step per method.
// Each variable is free or fixed at an end of its piece; w is always feasible.
struct ActiveSet {
  const Eigen::MatrixXd& H;
  const Eigen::LLT<Eigen::MatrixXd>& full;  // H factorised, for an all-free working set
  const Eigen::VectorXd &lo, &hi;
  const double c;          // the L1 weight on each piece (l1 / 2)
  const Eigen::VectorXd g;  // B^T d + mu w_prev
  const double scale;      // of H w and g, for the round-off threshold of multipliers
  Eigen::VectorXd w, sign;
  std::vector<Piece> P;
  std::vector<State> state;
  std::vector<Eigen::Index> F;  // the free variables of the current working set

  // Start from the previous weights, clamped; variables on a bound start fixed there.
  ActiveSet(const Eigen::MatrixXd& H, const Eigen::LLT<Eigen::MatrixXd>& full, const Eigen::VectorXd& lo,
            const Eigen::VectorXd& hi, double c, Eigen::VectorXd g, const Eigen::VectorXd& wp)
      : H(H), full(full), lo(lo), hi(hi), c(c), g(std::move(g)),
        scale(this->g.cwiseAbs().maxCoeff() + c), w(wp.cwiseMax(lo).cwiseMin(hi)), sign(wp.size()),
        P(size_t(wp.size())), state(size_t(wp.size())) {
    for (Eigen::Index i = 0; i < w.size(); ++i) {
      P[i] = piece(lo[i], hi[i], w[i] < 0 ? -1 : +1, c > 0);
      state[i] = w[i] == P[i].a ? kAtLow : w[i] == P[i].b ? kAtHigh : kFree;
    }
  }

  // Gather the free variables (and every piece's sign); false when none is free.
  bool collect_free() {
    F.clear();
    for (Eigen::Index i = 0; i < w.size(); ++i) {
      if (state[i] == kFree) F.push_back(i);
      sign[i] = P[i].sign;
    }
    return !F.empty();
  }

  // The minimiser over the free variables with the fixed ones where they are:
  // H_FF x = g_F - c sign_F - H_FX w_X.
  Eigen::VectorXd free_minimiser() const {
    Eigen::VectorXd fixed = w;
    for (Eigen::Index i : F) fixed[i] = 0;
    const Eigen::VectorXd r = g - c * sign - H * fixed;
    const Eigen::Index n = static_cast<Eigen::Index>(F.size());
    if (n == w.size()) return full.solve(r);
    Eigen::MatrixXd Hf(n, n);
    Eigen::VectorXd rf(n);
    for (Eigen::Index p = 0; p < n; ++p) {
      rf[p] = r[F[p]];
      for (Eigen::Index q = 0; q < n; ++q) Hf(p, q) = H(F[p], F[q]);
    }
    Eigen::LLT<Eigen::MatrixXd> llt(Hf);
    // A principal block of a positive definite H is positive definite; LDLT only guards round-off.
    return llt.info() == Eigen::Success ? Eigen::VectorXd(llt.solve(rf)) : Eigen::VectorXd(Hf.ldlt().solve(rf));
  }

  // Move the free variables towards free_minimiser() until the first bound met.
  // True when a bound stopped the step (that variable is now fixed there).
  bool step_to_free_minimiser() {
    const Eigen::VectorXd x = free_minimiser();
    const Eigen::Index n = static_cast<Eigen::Index>(F.size());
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
      return true;
    }
    for (Eigen::Index i : F) w[i] = std::min(std::max(w[i], P[i].a), P[i].b);
    return false;
  }

  // Free the fixed variable whose multiplier has the most wrong sign (at 0: whose
  // smooth gradient leaves [-c, c], onto the other piece). False when none does:
  // w satisfies the KKT conditions.
  bool release_worst_fixed() {
    const Eigen::VectorXd grad = H * w - g;  // smooth part of the gradient
    Eigen::Index best = -1;
    // Multipliers below round-off of H w and g count as zero.
    double worst = 1e-11 * (scale + H.diagonal().maxCoeff() * (1 + w.cwiseAbs().maxCoeff()));
    int best_sign = 0;
    for (Eigen::Index i = 0; i < w.size(); ++i) {
      if (state[i] == kFree) continue;
      const Piece& p = P[i];
      const double along = grad[i] + c * p.sign;  // derivative within the piece
      const bool roomy = p.a < p.b;
      double v = 0;
      int s = p.sign;
      if (state[i] == kAtLow) {
        if (roomy && -along > v) v = -along;
        if (p.a == 0 && p.sign > 0 && lo[i] < 0 && grad[i] - c > v) v = grad[i] - c, s = -1;
      } else {
        if (roomy && along > v) v = along;
        if (p.b == 0 && p.sign < 0 && hi[i] > 0 && -(grad[i] + c) > v) v = -(grad[i] + c), s = +1;
      }
      if (v > worst) worst = v, best = i, best_sign = s;
    }
    if (best < 0) return false;
    P[best] = piece(lo[best], hi[best], best_sign, c > 0);
    state[best] = kFree;
    return true;
  }
};

}  // namespace

BlendshapeSolver::BlendshapeSolver(const RowMatrix& B, const Eigen::Ref<const Eigen::VectorXd>& lo,
                                   const Eigen::Ref<const Eigen::VectorXd>& hi, double lambda, double mu, double l1)
    : BlendshapeSolver(RowMap(B.data(), B.rows(), B.cols()), lo, hi, lambda, mu, l1) {}

BlendshapeSolver::BlendshapeSolver(const RowMap& B, const Eigen::Ref<const Eigen::VectorXd>& lo,
                                   const Eigen::Ref<const Eigen::VectorXd>& hi, double lambda, double mu, double l1)
    : B_(B), lambda_(lambda), mu_(mu), l1_(l1) {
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
  const Eigen::Index bad = detail::first_nonfinite_row(B);
  require(bad < 0, "BlendshapeSolver: B row " + std::to_string(bad) + " contains NaN or infinite values");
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
  ActiveSet set(H_, full_, lo_, hi_, l1_ / 2, Btd + mu_ * wp, wp);
  BlendshapeFit fit;
  const int cap = 10 * static_cast<int>(K) + 100;
  while (true) {
    if (++fit.iterations > cap) {
      fit.converged = false;
      break;
    }
    // A step that stops at a bound fixes that variable: solve the new working set.
    if (set.collect_free() && set.step_to_free_minimiser()) continue;
    // At the minimiser for this working set: release a variable, or stop.
    if (!set.release_worst_fixed()) break;
  }
  return finish(fit, set.w, Btd, dtd, wp);
}

BlendshapeFit BlendshapeSolver::finish(BlendshapeFit fit, const Eigen::VectorXd& w, const Eigen::VectorXd& Btd,
                                       double dtd, const Eigen::VectorXd& wp) const {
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
