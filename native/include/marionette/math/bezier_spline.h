#pragma once
// Evaluation of a piecewise Bezier curve (the segments that Catmull-Rom,
// Hermite and B-spline constructions produce).
#include <Eigen/Core>

#include "marionette/math/curve_types.h"

namespace marionette {

// segments:   #S*(n+1) by d control points, segment s in rows s(n+1) .. s(n+1)+n
// degree:     n, 0..bezier_max_degree (3 for the cubic splines)
// knots:      #S+1 strictly increasing parameters t_0 < ... < t_S, or empty for
//             t_s = s. Segment s covers [t_s, t_(s+1)] with local u = (t - t_s) / h_s,
//             h_s = t_(s+1) - t_s; a knot belongs to the segment that starts there
//             (the last knot to the last segment).
// t:          #T parameters in [t_0, t_S]
// derivative: k >= 0; values are d^k f / dt^k = h_s^-k d^k f_s / du^k
// values:     #T by d output
// Throws invalid_input for a bad size, NaN, non-increasing knots or t outside [t_0, t_S].
template <typename T>
void bezier_spline(const Eigen::Ref<const CurveRows<T>>& segments, int degree,
                   const Eigen::Ref<const CurveVector<T>>& knots, const Eigen::Ref<const CurveVector<T>>& t,
                   int derivative, Eigen::Ref<CurveRows<T>> values);

}  // namespace marionette
