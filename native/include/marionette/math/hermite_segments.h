#pragma once
// Piecewise cubic Hermite data (points and tangents at knots) as cubic Bezier segments.
#include <Eigen/Core>

#include "marionette/math/curve_types.h"

namespace marionette {

// points:   #P by d points p_i (#P >= 2), the curve passes p_i at t_i
// tangents: #P by d first derivatives p'_i = df/dt at t_i
// knots:    #P strictly increasing t_i, or empty for t_i = i
// segments: output #4(P-1) by d cubic Bezier control points, for segment i
//           (h_i = t_(i+1) - t_i, and df/du = h_i df/dt on it):
//           b0 = p_i, b1 = p_i + h_i p'_i / 3, b2 = p_(i+1) - h_i p'_(i+1) / 3, b3 = p_(i+1).
// Evaluate with bezier_spline(segments, 3, knots, ...).
template <typename T>
void hermite_segments(const Eigen::Ref<const CurveRows<T>>& points, const Eigen::Ref<const CurveRows<T>>& tangents,
                      const Eigen::Ref<const CurveVector<T>>& knots, CurveRows<T>& segments);

}  // namespace marionette
