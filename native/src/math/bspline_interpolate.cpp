#include "marionette/math/bspline_interpolate.h"

#include <vector>

#include "curve_detail.h"

namespace marionette {

template <typename T>
void bspline_interpolate(const Eigen::Ref<const CurveRows<T>>& points, SplineEnds ends,
                         const Eigen::Ref<const CurveVector<T>>& start_tangent,
                         const Eigen::Ref<const CurveVector<T>>& end_tangent, CurveRows<T>& control) {
  using namespace curve_detail;
  require_points(points, 2, "bspline_interpolate");
  const bool clamped = ends == SplineEnds::clamped;
  require(clamped || ends == SplineEnds::natural, "bspline_interpolate: unknown end condition");
  if (clamped) {
    require_vector(start_tangent, points.cols(), "bspline_interpolate: start_tangent");
    require_vector(end_tangent, points.cols(), "bspline_interpolate: end_tangent");
  }
  const Index m = points.rows() - 1;
  // Unknowns c_1..c_(m+1); rows j: c_j + 4 c_(j+1) + c_(j+2) = 6 p_j, with c_0 and
  // c_(m+2) eliminated through the end conditions.
  std::vector<double> a(m + 1, 1.0), b(m + 1, 4.0), c(m + 1, 1.0);
  CurveRows<double> r = 6.0 * points.template cast<double>();
  CurveVector<double> d0, d1;
  if (clamped) {  // c_0 = c_2 - 2 d0, c_(m+2) = c_m + 2 d1
    d0 = start_tangent.template cast<double>(), d1 = end_tangent.template cast<double>();
    c[0] = 2.0, r.row(0) += 2.0 * d0.transpose();
    a[m] = 2.0, r.row(m) -= 2.0 * d1.transpose();
  } else {  // c_0 = 2 c_1 - c_2 leaves 6 c_1 = 6 p_0
    b[0] = 6.0, c[0] = 0.0;
    b[m] = 6.0, a[m] = 0.0;
  }
  solve_tridiagonal(a, b, c, r);
  CurveRows<double> all(m + 3, points.cols());
  all.middleRows(1, m + 1) = r;
  if (clamped) {
    all.row(0) = all.row(2) - 2.0 * d0.transpose();
    all.row(m + 2) = all.row(m) + 2.0 * d1.transpose();
  } else {
    all.row(0) = 2.0 * all.row(1) - all.row(2);
    all.row(m + 2) = 2.0 * all.row(m + 1) - all.row(m);
  }
  control = all.cast<T>();
}

#define MARIONETTE_BSPLINE_INTERPOLATE(T)                                                          \
  template void bspline_interpolate<T>(const Eigen::Ref<const CurveRows<T>>&, SplineEnds,          \
                                       const Eigen::Ref<const CurveVector<T>>&,                    \
                                       const Eigen::Ref<const CurveVector<T>>&, CurveRows<T>&);
MARIONETTE_BSPLINE_INTERPOLATE(float)
MARIONETTE_BSPLINE_INTERPOLATE(double)
#undef MARIONETTE_BSPLINE_INTERPOLATE

}  // namespace marionette
