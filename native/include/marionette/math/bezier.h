#pragma once
// Bezier curves evaluated as Bernstein sums f(u) = sum_i b_i B_i^n(u).
#include <Eigen/Core>

#include "marionette/math/curve_types.h"

namespace marionette {

// points: #P by d control points b_0..b_n (degree n = #P - 1 <= bezier_max_degree)
// u:      #U parameters (any finite value; the curve spans u in [0, 1])
// values: #U by d output, values.row(k) = f(u[k])
// Works in the Bernstein basis (see bernstein.h), never the monomial form, so
// it stays accurate at high degree. Throws invalid_input for NaN, no points,
// degree too high or a wrongly sized output.
template <typename T>
void bezier(const Eigen::Ref<const CurveRows<T>>& points, const Eigen::Ref<const CurveVector<T>>& u,
            Eigen::Ref<CurveRows<T>> values);

}  // namespace marionette
