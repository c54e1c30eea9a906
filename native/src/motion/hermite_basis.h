#pragma once
// The cubic Hermite basis and segment lookup shared by hermite_fit and
// hermite_evaluate (private to native/src/motion).
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <string>

#include "marionette/error.h"

namespace marionette::motion_detail {

struct HermiteWeights {
  double h00, h10, h01, h11;  // value i, slope i (times h), value i+1, slope i+1 (times h)
};

inline HermiteWeights hermite_weights(double u) {
  const double u2 = u * u, u3 = u2 * u;
  return {2 * u3 - 3 * u2 + 1, u3 - 2 * u2 + u, -2 * u3 + 3 * u2, u3 - u2};
}

// The segment i (0 <= i <= #K-2) holding time x: the last knot <= x, clamped.
inline Eigen::Index segment_of(const Eigen::Ref<const Eigen::VectorXd>& knots, double x) {
  const double* begin = knots.data();
  const double* end = begin + knots.size();
  const Eigen::Index i = Eigen::Index(std::upper_bound(begin, end, x) - begin) - 1;
  return std::clamp<Eigen::Index>(i, 0, knots.size() - 2);
}

inline void require_knots(const Eigen::Ref<const Eigen::VectorXd>& knots) {
  require(knots.size() >= 2, "knots: need at least 2, got " + std::to_string(knots.size()));
  for (Eigen::Index i = 0; i < knots.size(); ++i) {
    require(std::isfinite(knots(i)), "knots: entry " + std::to_string(i) + " is NaN or infinite");
    require(i == 0 || knots(i) > knots(i - 1),
            "knots: must be strictly increasing (entry " + std::to_string(i) + ")");
  }
}

}  // namespace marionette::motion_detail
