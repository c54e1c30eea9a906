#include "marionette/motion/dtw_align.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "marionette/error.h"

namespace marionette {

using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

void dtw_align(const Eigen::Ref<const RowMatrix>& A, const Eigen::Ref<const RowMatrix>& B,
               Eigen::Matrix<int, Eigen::Dynamic, 2, Eigen::RowMajor>& path, Eigen::VectorXd& tau, double& cost) {
  const Eigen::Index n = A.rows(), m = B.rows();
  require(n >= 1 && m >= 1, "A, B: expected at least one pose each");
  require(A.cols() == B.cols(), "A, B: expected poses of the same size");
  require(A.allFinite() && B.allFinite(), "A, B: contain NaN or infinite values");
  const Eigen::VectorXd na = A.rowwise().squaredNorm(), nb = B.rowwise().squaredNorm();
  // back-pointer per cell: 0 diagonal, 1 from above (i-1, j), 2 from the left (i, j-1)
  std::vector<std::uint8_t> from(static_cast<std::size_t>(n) * m);
  Eigen::VectorXd prev(m), cur(m);
  const double inf = std::numeric_limits<double>::infinity();
  constexpr Eigen::Index kBlock = 128;
  RowMatrix G;
  for (Eigen::Index i0 = 0; i0 < n; i0 += kBlock) {
    const Eigen::Index rows = std::min(kBlock, n - i0);
    G.noalias() = A.middleRows(i0, rows) * B.transpose();  // one GEMM per block of rows
    for (Eigen::Index r = 0; r < rows; ++r) {
      const Eigen::Index i = i0 + r;
      for (Eigen::Index j = 0; j < m; ++j) {
        const double d = std::sqrt(std::max(0.0, na(i) + nb(j) - 2 * G(r, j)));
        double best = inf;
        std::uint8_t dir = 0;
        if (i == 0 && j == 0) {
          best = 0;
        } else {
          if (i > 0 && j > 0) best = prev(j - 1);
          if (i > 0 && prev(j) < best) best = prev(j), dir = 1;
          if (j > 0 && cur(j - 1) < best) best = cur(j - 1), dir = 2;
        }
        cur(j) = best + d;
        from[static_cast<std::size_t>(i) * m + j] = dir;
      }
      std::swap(prev, cur);
    }
  }
  cost = prev(m - 1);
  std::vector<std::pair<int, int>> back;
  Eigen::Index i = n - 1, j = m - 1;
  for (;;) {
    back.emplace_back(static_cast<int>(i), static_cast<int>(j));
    if (i == 0 && j == 0) break;
    const std::uint8_t dir = from[static_cast<std::size_t>(i) * m + j];
    if (dir == 0) --i, --j;
    else if (dir == 1) --i;
    else --j;
  }
  path.resize(static_cast<Eigen::Index>(back.size()), 2);
  tau = Eigen::VectorXd::Zero(n);
  Eigen::VectorXd count = Eigen::VectorXd::Zero(n);
  for (std::size_t k = 0; k < back.size(); ++k) {
    const auto& p = back[back.size() - 1 - k];
    path(static_cast<Eigen::Index>(k), 0) = p.first;
    path(static_cast<Eigen::Index>(k), 1) = p.second;
    tau(p.first) += p.second;
    count(p.first) += 1;
  }
  tau.array() /= count.array();
}

}  // namespace marionette
