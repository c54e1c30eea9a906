#include "marionette/math/hermite_segments.h"

#include "curve_detail.h"

namespace marionette {

template <typename T>
void hermite_segments(const Eigen::Ref<const CurveRows<T>>& points, const Eigen::Ref<const CurveRows<T>>& tangents,
                      const Eigen::Ref<const CurveVector<T>>& knots, CurveRows<T>& segments) {
  using namespace curve_detail;
  require_points(points, 2, "hermite_segments");
  require(tangents.rows() == points.rows() && tangents.cols() == points.cols(),
          "hermite_segments: tangents must have the shape of points");
  require(tangents.allFinite(), "hermite_segments: tangents contain NaN or infinite values");
  require_knots(knots, points.rows(), "hermite_segments");
  const Index m = points.rows() - 1;
  segments.resize(4 * m, points.cols());
  for (Index i = 0; i < m; ++i) {
    const T third = static_cast<T>((knot(knots, i + 1) - knot(knots, i)) / 3.0);  // h_i / 3: df/du = h df/dt
    segments.row(4 * i) = points.row(i);
    segments.row(4 * i + 1) = points.row(i) + third * tangents.row(i);
    segments.row(4 * i + 2) = points.row(i + 1) - third * tangents.row(i + 1);
    segments.row(4 * i + 3) = points.row(i + 1);
  }
}

template void hermite_segments<float>(const Eigen::Ref<const CurveRows<float>>&, const Eigen::Ref<const CurveRows<float>>&,
                                      const Eigen::Ref<const CurveVector<float>>&, CurveRows<float>&);
template void hermite_segments<double>(const Eigen::Ref<const CurveRows<double>>&,
                                       const Eigen::Ref<const CurveRows<double>>&,
                                       const Eigen::Ref<const CurveVector<double>>&, CurveRows<double>&);

}  // namespace marionette
