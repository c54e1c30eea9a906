#pragma once
// de Casteljau's algorithm: a Bezier curve by repeated linear interpolation of
// its control points, and the subdivision of a curve at a parameter.
#include <Eigen/Core>

#include "marionette/math/curve_types.h"

namespace marionette {

// points: #P by d control points (degree #P - 1 <= bezier_max_degree)
// u:      #U parameters
// values: #U by d output, values.row(k) = b_0^n(u[k]), the apex of the triangle
//         b_i^r = (1 - u) b_i^(r-1) + u b_(i+1)^(r-1).
// Only convex combinations for u in [0, 1]: the reference evaluator.
template <typename T>
void de_casteljau(const Eigen::Ref<const CurveRows<T>>& points, const Eigen::Ref<const CurveVector<T>>& u,
                  Eigen::Ref<CurveRows<T>> values);

// Splits the curve at u into two Bezier curves of the same degree:
// left  (#P by d) = b_0^0, b_0^1, ..., b_0^n  traces f on [0, u],
// right (#P by d) = b_0^n, b_1^(n-1), ..., b_n^0 traces f on [u, 1].
template <typename T>
void de_casteljau_split(const Eigen::Ref<const CurveRows<T>>& points, T u, CurveRows<T>& left,
                        CurveRows<T>& right);

}  // namespace marionette
