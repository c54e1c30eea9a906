#include "marionette/math/bezier_spline.h"

#include <algorithm>
#include <vector>

#include "curve_detail.h"
#include "marionette/math/bernstein.h"
#include "marionette/math/bezier_derivative.h"

namespace marionette {

template <typename T>
void bezier_spline(const Eigen::Ref<const CurveRows<T>>& segments, int degree,
                   const Eigen::Ref<const CurveVector<T>>& knots, const Eigen::Ref<const CurveVector<T>>& t,
                   int derivative, Eigen::Ref<CurveRows<T>> values) {
  using namespace curve_detail;
  require_degree(degree, 0, "bezier_spline");
  const Index per = degree + 1;
  require(segments.rows() >= per && segments.rows() % per == 0,
          "bezier_spline: segments must be #S*(degree+1) = #S*" + std::to_string(per) + " rows, got " +
              std::to_string(segments.rows()));
  require_points(segments, per, "bezier_spline");
  const Index S = segments.rows() / per, d = segments.cols();
  require_knots(knots, S + 1, "bezier_spline");
  require(derivative >= 0, "bezier_spline: derivative order must be >= 0");
  require(t.allFinite(), "bezier_spline: t contains NaN or infinite values");
  const double lo = knot(knots, 0), hi = knot(knots, S);
  require(t.size() == 0 || (t.minCoeff() >= lo && t.maxCoeff() <= hi),
          "bezier_spline: t outside the knot range [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  require_output(values, t.size(), d, "bezier_spline");

  // Each segment's k-th hodograph (degree m), scaled by h^-k for d/dt.
  const int m = std::max(degree - derivative, 0);
  const Index per_d = m + 1;
  CurveRows<T> hodographs(S * per_d, d), one;
  std::vector<T> scale(S);
  for (Index s = 0; s < S; ++s) {
    bezier_derivative<T>(segments.middleRows(s * per, per), derivative, one);
    hodographs.middleRows(s * per_d, per_d) = one;
    scale[s] = static_cast<T>(std::pow(knot(knots, s + 1) - knot(knots, s), -derivative));
  }
  const Eigen::Ref<const CurveRows<T>> H(hodographs);
  const T* kn = knots.size() ? knots.data() : nullptr;
  T* out = values.data();
  const Index stride = values.outerStride();
  parallel_for(t.size(), [&](Index i) {
    const Index s = segment_of(kn, S, t[i]);
    const T t0 = kn ? kn[s] : T(s), h = kn ? kn[s + 1] - kn[s] : T(1);
    T basis[bezier_max_degree + 1];
    bernstein_basis(m, (t[i] - t0) / h, basis);
    for (Index j = 0; j < per_d; ++j) basis[j] *= scale[s];
    blend(basis, per_d, H, s * per_d, out + i * stride);
  });
}

#define MARIONETTE_BEZIER_SPLINE(T)                                                                               \
  template void bezier_spline<T>(const Eigen::Ref<const CurveRows<T>>&, int, const Eigen::Ref<const CurveVector<T>>&, \
                                 const Eigen::Ref<const CurveVector<T>>&, int, Eigen::Ref<CurveRows<T>>);
MARIONETTE_BEZIER_SPLINE(float)
MARIONETTE_BEZIER_SPLINE(double)
#undef MARIONETTE_BEZIER_SPLINE

}  // namespace marionette
