#include "marionette/motion/hermite_evaluate.h"

#include <cmath>
#include <string>

#include "hermite_basis.h"
#include "marionette/error.h"
#include "marionette/parallel.h"

namespace marionette {

using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

void hermite_evaluate(const Eigen::Ref<const Eigen::VectorXd>& knots, const Eigen::Ref<const RowMatrix>& values,
                      const Eigen::Ref<const RowMatrix>& slopes, const Eigen::Ref<const Eigen::VectorXd>& t,
                      RowMatrix& Y) {
  motion_detail::require_knots(knots);
  const Eigen::Index K = knots.size(), C = values.cols(), S = t.size();
  require(values.rows() == K, "values: expected " + std::to_string(K) + " rows (one per knot)");
  require(slopes.rows() == K && slopes.cols() == C, "slopes: expected the shape of values");
  require(values.allFinite() && slopes.allFinite(), "values, slopes: contain NaN or infinite values");
  require(t.allFinite(), "times: contain NaN or infinite values");
  Y.resize(S, C);
  parallel_for(S, S * C >= 65536 ? 2 : S + 1, [&](std::ptrdiff_t r) {
    const double x = t(r);
    if (x <= knots(0)) {
      Y.row(r) = values.row(0);
    } else if (x >= knots(K - 1)) {
      Y.row(r) = values.row(K - 1);
    } else {
      const Eigen::Index i = motion_detail::segment_of(knots, x);
      const double h = knots(i + 1) - knots(i);
      const auto w = motion_detail::hermite_weights((x - knots(i)) / h);
      Y.row(r) = w.h00 * values.row(i) + (w.h10 * h) * slopes.row(i) + w.h01 * values.row(i + 1) +
                 (w.h11 * h) * slopes.row(i + 1);
    }
  }, 256);
}

}  // namespace marionette
