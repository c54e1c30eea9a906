#include "marionette/math/bezier.h"

#include "curve_detail.h"
#include "marionette/math/bernstein.h"

namespace marionette {

template <typename T>
void bezier(const Eigen::Ref<const CurveRows<T>>& points, const Eigen::Ref<const CurveVector<T>>& u,
            Eigen::Ref<CurveRows<T>> values) {
  using namespace curve_detail;
  require_points(points, 1, "bezier");
  const int n = static_cast<int>(points.rows()) - 1;
  require_degree(n, 0, "bezier");
  require(u.allFinite(), "bezier: u contains NaN or infinite values");
  require_output(values, u.size(), points.cols(), "bezier");
  T* out = values.data();
  const Index stride = values.outerStride();
  parallel_for(u.size(), [&](Index i) {
    T basis[bezier_max_degree + 1];
    bernstein_basis(n, u[i], basis);
    blend(basis, n + 1, points, 0, out + i * stride);
  });
}

template void bezier<float>(const Eigen::Ref<const CurveRows<float>>&, const Eigen::Ref<const CurveVector<float>>&,
                            Eigen::Ref<CurveRows<float>>);
template void bezier<double>(const Eigen::Ref<const CurveRows<double>>&, const Eigen::Ref<const CurveVector<double>>&,
                             Eigen::Ref<CurveRows<double>>);

}  // namespace marionette
