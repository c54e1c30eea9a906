#pragma once
// Blendshape weights that best explain a displacement, with bounds:
//
//   min_w  |B w - d|^2 + lambda |w|^2 + mu |w - w_prev|^2 + l1 sum_i |w_i|
//   s.t.   lo <= w <= hi
//
// B is #M by #K: column i is target i's delta, flattened (x, y, z per vertex, or
// per marker); d is the #M displacement to explain (target minus base); w_prev
// the previous frame's weights (temporal smoothness). Up to a constant this is
// the box-constrained QP
//
//   min  1/2 w^T H w - g^T w + c sum_i |w_i|,   H = B^T B + (lambda + mu) I,
//                                               g = B^T d + mu w_prev,  c = l1 / 2,
//
// solved by a primal active-set method on the normal equations: H is formed
// once per problem (the #M #K^2 part) and only g changes per frame (#M #K).
// Each variable's range [lo, hi] is split at 0 when it straddles it, so that the
// L1 term is linear on each piece and 0 acts as one more bound; a variable
// fixed at a bound is released when its multiplier has the wrong sign (at 0,
// when the smooth gradient leaves [-c, c]). Each step solves the free block of H
// (a #K-sized Cholesky, the full one factorised up front when nothing is fixed)
// and stops at the first bound it meets. The result satisfies the KKT
// conditions to round-off: free variables have zero (sub)gradient, variables at
// lo a non-negative one, at hi a non-positive one. Not clamping: a clamped
// unconstrained solution is in general not the bounded optimum.
//
// A ridge of 1e-14 times the mean diagonal of B^T B is added to H (raised by
// factors of 100 until H factorises) so that a rank-deficient B (duplicate
// targets) with lambda = mu = 0 still solves; it moves the objective by about
// the ridge, relative.
#include <Eigen/Cholesky>
#include <Eigen/Core>

namespace marionette {

struct BlendshapeFit {
  Eigen::VectorXd weights;  // #K
  double objective = 0;     // the full objective above at weights
  double residual = 0;      // |B w - d| (from the normal equations, to ~1e-8 |d|)
  int iterations = 0;       // active-set steps
  bool converged = true;    // false only if the iteration cap (10 #K + 100) was hit
};

class BlendshapeSolver {
 public:
  using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

  using RowMap = Eigen::Map<const RowMatrix>;

  // Inputs:
  //   B       #M by #K target deltas (columns), finite, #K >= 1. Viewed, not
  //           copied (it can be most of a mesh times every key): it must outlive
  //           the solver, unchanged.
  //   lo, hi  #K bounds with lo <= hi (finite)
  //   lambda, mu, l1  >= 0
  // Throws marionette::invalid_input otherwise.
  BlendshapeSolver(const RowMap& B, const Eigen::Ref<const Eigen::VectorXd>& lo,
                   const Eigen::Ref<const Eigen::VectorXd>& hi, double lambda = 0, double mu = 0, double l1 = 0);
  BlendshapeSolver(const RowMatrix& B, const Eigen::Ref<const Eigen::VectorXd>& lo,
                   const Eigen::Ref<const Eigen::VectorXd>& hi, double lambda = 0, double mu = 0, double l1 = 0);
  // A temporary B would leave the view dangling.
  BlendshapeSolver(RowMatrix&& B, const Eigen::Ref<const Eigen::VectorXd>& lo,
                   const Eigen::Ref<const Eigen::VectorXd>& hi, double lambda = 0, double mu = 0, double l1 = 0) = delete;

  // Inputs:
  //   d       #M displacement
  //   w_prev  #K previous weights (also the warm start), or empty for zeros
  // Throws marionette::invalid_input on wrong sizes or non-finite values.
  BlendshapeFit solve(const Eigen::Ref<const Eigen::VectorXd>& d,
                      const Eigen::Ref<const Eigen::VectorXd>& w_prev = Eigen::VectorXd()) const;

  // The same QP given g = B^T d directly (and d^T d for the reported residual).
  BlendshapeFit solve_normal(const Eigen::VectorXd& Btd, double dtd, const Eigen::VectorXd& w_prev) const;

  // The objective at w, evaluated directly from B (#M #K work).
  double objective(const Eigen::Ref<const Eigen::VectorXd>& w, const Eigen::Ref<const Eigen::VectorXd>& d,
                   const Eigen::Ref<const Eigen::VectorXd>& w_prev = Eigen::VectorXd()) const;

  Eigen::Index keys() const { return B_.cols(); }
  Eigen::Index rows() const { return B_.rows(); }
  const Eigen::MatrixXd& normal_matrix() const { return H_; }  // H (with the ridge)
  const Eigen::VectorXd& lower() const { return lo_; }
  const Eigen::VectorXd& upper() const { return hi_; }
  double lambda() const { return lambda_; }
  double mu() const { return mu_; }
  double l1() const { return l1_; }

 private:
  Eigen::VectorXd transpose_times(const Eigen::Ref<const Eigen::VectorXd>& d) const;  // B^T d
  // The fit's weights, residual and objective at the active set's result w.
  BlendshapeFit finish(BlendshapeFit fit, const Eigen::VectorXd& w, const Eigen::VectorXd& Btd, double dtd,
                       const Eigen::VectorXd& wp) const;
  RowMap B_;
  Eigen::VectorXd lo_, hi_;
  double lambda_, mu_, l1_;
  Eigen::MatrixXd BtB_, H_;
  Eigen::LLT<Eigen::MatrixXd> full_;  // H, for steps with every variable free
};

}  // namespace marionette
