#include "marionette/math/de_casteljau.h"

#include "curve_detail.h"

namespace marionette {

namespace {
template <typename T>
void require_curve(const Eigen::Ref<const CurveRows<T>>& points, const char* what) {
  curve_detail::require_points(points, 1, what);
  curve_detail::require_degree(static_cast<int>(points.rows()) - 1, 0, what);
}
}  // namespace

template <typename T>
void de_casteljau(const Eigen::Ref<const CurveRows<T>>& points, const Eigen::Ref<const CurveVector<T>>& u,
                  Eigen::Ref<CurveRows<T>> values) {
  using namespace curve_detail;
  require_curve<T>(points, "de_casteljau");
  require(u.allFinite(), "de_casteljau: u contains NaN or infinite values");
  require_output(values, u.size(), points.cols(), "de_casteljau");
  const Index n = points.rows() - 1, d = points.cols();
  parallel_for(u.size(), [&](Index k) {
    const T t = u[k], s = T(1) - t;
    T w[bezier_max_degree + 1] = {};
    for (Index c = 0; c < d; ++c) {  // one coordinate at a time: the triangle fits on the stack
      for (Index i = 0; i <= n; ++i) w[i] = points(i, c);
      for (Index r = n; r > 0; --r)
        for (Index i = 0; i < r; ++i) w[i] = s * w[i] + t * w[i + 1];
      values(k, c) = w[0];
    }
  });
}

template <typename T>
void de_casteljau_split(const Eigen::Ref<const CurveRows<T>>& points, T u, CurveRows<T>& left, CurveRows<T>& right) {
  require_curve<T>(points, "de_casteljau_split");
  require(std::isfinite(u), "de_casteljau_split: u is NaN or infinite");
  const Eigen::Index n = points.rows() - 1;
  CurveRows<T> w = points;
  left.resize(n + 1, points.cols());
  right.resize(n + 1, points.cols());
  left.row(0) = w.row(0);
  right.row(n) = w.row(n);
  for (Eigen::Index r = 1; r <= n; ++r) {  // after level r, w.row(i) = b_i^r
    for (Eigen::Index i = 0; i + r <= n; ++i) w.row(i) = (T(1) - u) * w.row(i) + u * w.row(i + 1);
    left.row(r) = w.row(0);
    right.row(n - r) = w.row(n - r);
  }
}

#define MARIONETTE_DE_CASTELJAU(T)                                                                           \
  template void de_casteljau<T>(const Eigen::Ref<const CurveRows<T>>&, const Eigen::Ref<const CurveVector<T>>&, \
                                Eigen::Ref<CurveRows<T>>);                                                   \
  template void de_casteljau_split<T>(const Eigen::Ref<const CurveRows<T>>&, T, CurveRows<T>&, CurveRows<T>&);
MARIONETTE_DE_CASTELJAU(float)
MARIONETTE_DE_CASTELJAU(double)
MARIONETTE_DE_CASTELJAU(long double)  // the high-precision reference of the tests
#undef MARIONETTE_DE_CASTELJAU

}  // namespace marionette
