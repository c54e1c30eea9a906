#include "marionette/math/catmull_rom.h"

#include "curve_detail.h"
#include "marionette/math/hermite_segments.h"

namespace marionette {

template <typename T>
void catmull_rom(const Eigen::Ref<const CurveRows<T>>& points, const Eigen::Ref<const CurveVector<T>>& knots,
                 CatmullRomEnds ends, CurveRows<T>& segments) {
  using namespace curve_detail;
  require_points(points, 2, "catmull_rom");
  require_knots(knots, points.rows(), "catmull_rom");
  const Index m = points.rows() - 1;
  auto t = [&](Index i) { return knot(knots, i); };
  // Tangents df/dt in double; s_i = (p_(i+1) - p_(i-1)) / (t_(i+1) - t_(i-1)) inside.
  const CurveRows<double> p = points.template cast<double>();
  CurveRows<double> s(m + 1, p.cols());
  for (Index i = 1; i < m; ++i) s.row(i) = (p.row(i + 1) - p.row(i - 1)) / (t(i + 1) - t(i - 1));
  const Eigen::RowVectorXd chord0 = (p.row(1) - p.row(0)) / (t(1) - t(0));
  const Eigen::RowVectorXd chord1 = (p.row(m) - p.row(m - 1)) / (t(m) - t(m - 1));
  if (m == 1 || ends == CatmullRomEnds::linear) {  // with 2 points every rule is the chord
    s.row(0) = chord0;
    s.row(m) = chord1;
  } else if (ends == CatmullRomEnds::phantom) {  // p_-1 = 2p_0 - p_1 at t_-1 = 2t_0 - t_1, alike at the end
    s.row(0) = (p.row(1) - (2.0 * p.row(0) - p.row(1))) / (t(1) - (2.0 * t(0) - t(1)));
    s.row(m) = ((2.0 * p.row(m) - p.row(m - 1)) - p.row(m - 1)) / ((2.0 * t(m) - t(m - 1)) - t(m - 1));
  } else if (ends == CatmullRomEnds::natural) {  // f'' = 0 at the end: 2 s_0 + s_1 = 3 chord
    s.row(0) = (3.0 * chord0 - s.row(1)) / 2.0;
    s.row(m) = (3.0 * chord1 - s.row(m - 1)) / 2.0;
  } else {
    throw invalid_input("catmull_rom: unknown end condition");
  }
  const CurveRows<T> tangents = s.cast<T>();
  hermite_segments<T>(points, tangents, knots, segments);
}

template void catmull_rom<float>(const Eigen::Ref<const CurveRows<float>>&, const Eigen::Ref<const CurveVector<float>>&,
                                 CatmullRomEnds, CurveRows<float>&);
template void catmull_rom<double>(const Eigen::Ref<const CurveRows<double>>&,
                                  const Eigen::Ref<const CurveVector<double>>&, CatmullRomEnds, CurveRows<double>&);

}  // namespace marionette
