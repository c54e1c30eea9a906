#pragma once
// C2 cubic Hermite splines: the tangents that make a piecewise cubic Hermite
// interpolant twice continuously differentiable.
#include <Eigen/Core>

#include "marionette/math/curve_types.h"

namespace marionette {

// points:        #P by d points p_0..p_m (#P >= 2)
// knots:         #P strictly increasing t_i, or empty for uniform t_i = i
// ends:          natural (f'' = 0 at both ends) or clamped (given end slopes)
// start_tangent, end_tangent: d-vectors df/dt at t_0 and t_m when clamped (ignored when natural)
// tangents:      output #P by d, p'_i = df/dt at t_i, solving (h_i = t_(i+1) - t_i,
//                delta_i = (p_(i+1) - p_i) / h_i) for i = 1..m-1:
//                  h_i p'_(i-1) + 2 (h_(i-1) + h_i) p'_i + h_(i-1) p'_(i+1) = 3 (h_i delta_(i-1) + h_(i-1) delta_i),
//                which on uniform knots is the notes' p'_(i-1) + 4 p'_i + p'_(i+1) = 3 (p_(i+1) - p_(i-1)),
//                with natural ends 2 p'_0 + p'_1 = 3 delta_0, p'_(m-1) + 2 p'_m = 3 delta_(m-1).
// The system is strictly diagonally dominant: a Thomas solve without pivoting.
// Pass the result to hermite_segments() to evaluate.
template <typename T>
void hermite_spline(const Eigen::Ref<const CurveRows<T>>& points, const Eigen::Ref<const CurveVector<T>>& knots,
                    SplineEnds ends, const Eigen::Ref<const CurveVector<T>>& start_tangent,
                    const Eigen::Ref<const CurveVector<T>>& end_tangent, CurveRows<T>& tangents);

}  // namespace marionette
