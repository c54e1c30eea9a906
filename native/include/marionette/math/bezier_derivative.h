#pragma once
// Control points of the derivative curves of a Bezier curve.
#include <Eigen/Core>

#include "marionette/math/curve_types.h"

namespace marionette {

// points:     #P by d control points of f (degree n = #P - 1 <= bezier_max_degree)
// order:      k >= 0
// derivative: output, (n - k + 1) by d control points of the degree n - k Bezier
//             curve d^k f / du^k; for k = 1 they are n (b_(i+1) - b_i). When
//             k > n the derivative vanishes: one zero row.
// Evaluate d^k f/du^k at u with bezier() on these points.
template <typename T>
void bezier_derivative(const Eigen::Ref<const CurveRows<T>>& points, int order, CurveRows<T>& derivative);

}  // namespace marionette
