#include "marionette/math/hermite_spline.h"

#include <vector>

#include "curve_detail.h"

namespace marionette {

template <typename T>
void hermite_spline(const Eigen::Ref<const CurveRows<T>>& points, const Eigen::Ref<const CurveVector<T>>& knots,
                    SplineEnds ends, const Eigen::Ref<const CurveVector<T>>& start_tangent,
                    const Eigen::Ref<const CurveVector<T>>& end_tangent, CurveRows<T>& tangents) {
  using namespace curve_detail;
  require_points(points, 2, "hermite_spline");
  require_knots(knots, points.rows(), "hermite_spline");
  const bool clamped = ends == SplineEnds::clamped;
  require(clamped || ends == SplineEnds::natural, "hermite_spline: unknown end condition");
  if (clamped) {
    require_vector(start_tangent, points.cols(), "hermite_spline: start_tangent");
    require_vector(end_tangent, points.cols(), "hermite_spline: end_tangent");
  }
  const Index m = points.rows() - 1;
  const CurveRows<double> p = points.template cast<double>();
  std::vector<double> h(m), a(m + 1, 0.0), b(m + 1), c(m + 1, 0.0);
  for (Index i = 0; i < m; ++i) h[i] = knot(knots, i + 1) - knot(knots, i);
  auto delta = [&](Index i) -> Eigen::RowVectorXd { return (p.row(i + 1) - p.row(i)) / h[i]; };
  CurveRows<double> r(m + 1, p.cols());
  for (Index i = 1; i < m; ++i) {  // C2 at interior knot i
    a[i] = h[i];
    b[i] = 2.0 * (h[i - 1] + h[i]);
    c[i] = h[i - 1];
    r.row(i) = 3.0 * (h[i] * delta(i - 1) + h[i - 1] * delta(i));
  }
  if (clamped) {
    b[0] = b[m] = 1.0;
    r.row(0) = start_tangent.template cast<double>().transpose();
    r.row(m) = end_tangent.template cast<double>().transpose();
  } else {  // natural: f'' = 0 at t_0 and t_m
    b[0] = 2.0, c[0] = 1.0, r.row(0) = 3.0 * delta(0);
    a[m] = 1.0, b[m] = 2.0, r.row(m) = 3.0 * delta(m - 1);
  }
  solve_tridiagonal(a, b, c, r);
  tangents = r.cast<T>();
}

#define MARIONETTE_HERMITE_SPLINE(T)                                                                            \
  template void hermite_spline<T>(const Eigen::Ref<const CurveRows<T>>&, const Eigen::Ref<const CurveVector<T>>&, \
                                  SplineEnds, const Eigen::Ref<const CurveVector<T>>&,                         \
                                  const Eigen::Ref<const CurveVector<T>>&, CurveRows<T>&);
MARIONETTE_HERMITE_SPLINE(float)
MARIONETTE_HERMITE_SPLINE(double)
#undef MARIONETTE_HERMITE_SPLINE

}  // namespace marionette
