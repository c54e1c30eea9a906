#include "marionette/math/bezier_derivative.h"

#include "curve_detail.h"

namespace marionette {

template <typename T>
void bezier_derivative(const Eigen::Ref<const CurveRows<T>>& points, int order, CurveRows<T>& derivative) {
  curve_detail::require_points(points, 1, "bezier_derivative");
  const int n = static_cast<int>(points.rows()) - 1;
  curve_detail::require_degree(n, 0, "bezier_derivative");
  require(order >= 0, "bezier_derivative: order must be >= 0, got " + std::to_string(order));
  if (order > n) {
    derivative = CurveRows<T>::Zero(1, points.cols());
    return;
  }
  CurveRows<T> w = points;
  for (int k = 0; k < order; ++k) {  // one derivative: degree m -> m - 1, m (b_(i+1) - b_i)
    const int m = n - k;
    for (int i = 0; i < m; ++i) w.row(i) = T(m) * (w.row(i + 1) - w.row(i));
  }
  derivative = w.topRows(n - order + 1);
}

template void bezier_derivative<float>(const Eigen::Ref<const CurveRows<float>>&, int, CurveRows<float>&);
template void bezier_derivative<double>(const Eigen::Ref<const CurveRows<double>>&, int, CurveRows<double>&);

}  // namespace marionette
