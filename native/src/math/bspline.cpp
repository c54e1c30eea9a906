#include "marionette/math/bspline.h"

#include "curve_detail.h"
#include "marionette/math/bezier_spline.h"
#include "marionette/math/cubic_basis.h"

namespace marionette {

template <typename T>
void bspline_segments(const Eigen::Ref<const CurveRows<T>>& control, CurveRows<T>& segments) {
  curve_detail::require_points(control, 4, "bspline");
  const Eigen::Index S = control.rows() - 3;
  CurveRows<T> windows(4 * S, control.cols());  // segment j: c_j..c_(j+3)
  for (Eigen::Index j = 0; j < S; ++j) windows.middleRows(4 * j, 4) = control.middleRows(j, 4);
  convert_cubic_basis<T>(windows, CubicBasis::bspline, CubicBasis::bezier, segments);
}

template <typename T>
void bspline(const Eigen::Ref<const CurveRows<T>>& control, const Eigen::Ref<const CurveVector<T>>& u, int derivative,
             Eigen::Ref<CurveRows<T>> values) {
  CurveRows<T> segments;
  bspline_segments<T>(control, segments);
  bezier_spline<T>(segments, 3, CurveVector<T>(), u, derivative, values);
}

#define MARIONETTE_BSPLINE(T)                                                                                 \
  template void bspline_segments<T>(const Eigen::Ref<const CurveRows<T>>&, CurveRows<T>&);                    \
  template void bspline<T>(const Eigen::Ref<const CurveRows<T>>&, const Eigen::Ref<const CurveVector<T>>&, int, \
                           Eigen::Ref<CurveRows<T>>);
MARIONETTE_BSPLINE(float)
MARIONETTE_BSPLINE(double)
#undef MARIONETTE_BSPLINE

}  // namespace marionette
