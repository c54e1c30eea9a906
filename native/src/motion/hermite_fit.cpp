#include "marionette/motion/hermite_fit.h"

#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "hermite_basis.h"
#include "marionette/error.h"
#include "marionette/parallel.h"

namespace marionette {

using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using motion_detail::hermite_weights;
using motion_detail::segment_of;

void hermite_fit(const Eigen::Ref<const Eigen::VectorXd>& t, const Eigen::Ref<const RowMatrix>& Y,
                 const Eigen::Ref<const Eigen::VectorXd>& knots, double smoothing, RowMatrix& values,
                 RowMatrix& slopes) {
  motion_detail::require_knots(knots);
  const Eigen::Index S = t.size(), C = Y.cols(), K = knots.size();
  require(Y.rows() == S, "samples: " + std::to_string(Y.rows()) + " rows for " + std::to_string(S) + " times");
  require(std::isfinite(smoothing) && smoothing >= 0, "smoothing: must be finite and >= 0");
  for (Eigen::Index r = 0; r < S; ++r)
    require(std::isfinite(t(r)) && t(r) >= knots(0) && t(r) <= knots(K - 1),
            "times: entry " + std::to_string(r) + " is NaN or outside the knots' span");
  const std::ptrdiff_t bad = parallel_first_failure(S, 4096, [&](std::ptrdiff_t r) { return Y.row(r).allFinite(); });
  require(bad < 0, "samples: row " + std::to_string(bad) + " has NaN or infinite values");

  // Unknowns (2i: p_i, 2i+1: s_i = m_i c_i) with c_i the mean length of the knot's
  // segments, so that slope columns are of the same size as value columns.
  Eigen::VectorXd h = knots.tail(K - 1) - knots.head(K - 1), c(K);
  for (Eigen::Index i = 0; i < K; ++i)
    c(i) = i == 0 ? h(0) : i == K - 1 ? h(K - 2) : 0.5 * (h(i - 1) + h(i));

  std::vector<Eigen::Triplet<double>> data;
  data.reserve(size_t(4 * S));
  for (Eigen::Index r = 0; r < S; ++r) {
    const Eigen::Index i = segment_of(knots, t(r));
    const auto w = hermite_weights((t(r) - knots(i)) / h(i));
    const int row = int(r), col = int(2 * i);
    data.emplace_back(row, col, w.h00);
    data.emplace_back(row, col + 1, w.h10 * h(i) / c(i));
    data.emplace_back(row, col + 2, w.h01);
    data.emplace_back(row, col + 3, w.h11 * h(i) / c(i + 1));
  }
  Eigen::SparseMatrix<double> A(S, 2 * K);
  A.setFromTriplets(data.begin(), data.end());
  const Eigen::SparseMatrix<double> At = A.transpose();
  Eigen::SparseMatrix<double> N = At * A;

  if (smoothing > 0 && K > 2) {
    // Rows of the second-derivative jump at each interior knot (y'' from each side).
    std::vector<Eigen::Triplet<double>> jump;
    for (Eigen::Index j = 1; j + 1 < K; ++j) {
      const double a = h(j - 1), b = h(j), w = std::min(a, b), s = std::sqrt(smoothing) * w * w;
      const int row = int(j - 1), col = int(2 * (j - 1));
      jump.emplace_back(row, col, s * -6 / (a * a));
      jump.emplace_back(row, col + 1, s * -2 / a / c(j - 1));
      jump.emplace_back(row, col + 2, s * (6 / (a * a) - 6 / (b * b)));
      jump.emplace_back(row, col + 3, s * (-4 / a - 4 / b) / c(j));
      jump.emplace_back(row, col + 4, s * 6 / (b * b));
      jump.emplace_back(row, col + 5, s * -2 / b / c(j + 1));
    }
    // Not-a-knot at the second and the last-but-one knots (the third derivative
    // continues), so the end slopes of knots with few samples are a cubic's too.
    int row = int(K - 2);
    const Eigen::Index ends[2] = {1, K - 2};
    for (int e = 0; e < (K == 3 ? 1 : 2); ++e) {  // one knot when K == 3
      const Eigen::Index j = ends[e];
      const double a = h(j - 1), b = h(j), w = std::min(a, b), s = std::sqrt(smoothing) * w * w * w;
      const int col = int(2 * (j - 1));
      // y''' on a segment: (12 p_i + 6 h m_i - 12 p_{i+1} + 6 h m_{i+1}) / h^3; row = y'''_j - y'''_{j-1}
      jump.emplace_back(row, col, s * -12 / (a * a * a));
      jump.emplace_back(row, col + 1, s * -6 / (a * a) / c(j - 1));
      jump.emplace_back(row, col + 2, s * (12 / (a * a * a) + 12 / (b * b * b)));
      jump.emplace_back(row, col + 3, s * (6 / (b * b) - 6 / (a * a)) / c(j));
      jump.emplace_back(row, col + 4, s * -12 / (b * b * b));
      jump.emplace_back(row, col + 5, s * 6 / (b * b) / c(j + 1));
      ++row;
    }
    Eigen::SparseMatrix<double> R(row, 2 * K);
    R.setFromTriplets(jump.begin(), jump.end());
    N += Eigen::SparseMatrix<double>(R.transpose()) * R;
  }
  double top = 0;
  for (Eigen::Index k = 0; k < N.outerSize(); ++k) top = std::max(top, N.coeff(k, k));
  Eigen::SparseMatrix<double> ridge(2 * K, 2 * K);
  ridge.setIdentity();
  N += ridge * (1e-12 * (top > 0 ? top : 1.0));

  // Banded: the natural ordering factors it without fill outside the band.
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>, Eigen::Lower, Eigen::NaturalOrdering<int>> ldlt(N);
  require(ldlt.info() == Eigen::Success && ldlt.vectorD().minCoeff() > 0,
          "hermite_fit: the normal equations could not be factored");

  values.resize(K, C);
  slopes.resize(K, C);
  // Channels in chunks, in parallel: each solves its right-hand sides A^T y.
  parallel_chunks(
      C, S * C >= 65536 ? 2 : C + 1,
      [&](std::ptrdiff_t a, std::ptrdiff_t b) {
        const Eigen::MatrixXd rhs = At * Y.middleCols(a, b - a);
        const Eigen::MatrixXd x = ldlt.solve(rhs);
        for (Eigen::Index i = 0; i < K; ++i) {
          values.row(i).segment(a, b - a) = x.row(2 * i);
          slopes.row(i).segment(a, b - a) = x.row(2 * i + 1) / c(i);
        }
      },
      8);
}

}  // namespace marionette
