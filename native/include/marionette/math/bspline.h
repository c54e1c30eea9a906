#pragma once
// Uniform cubic B-spline curves.
//
// Control points c_0..c_(C-1) (C >= 4) define C - 3 segments; segment j uses
// c_j..c_(j+3) with the basis matrix 1/6 [1 -3 3 -1; 4 0 -6 3; 1 3 3 -3; 0 0 0 1]
// (see cubic_basis.h) on the global parameter u in [j, j+1]; so u spans [0, C - 3].
// This is the B-spline with the uniform knot vector (-3, -2, ..., C) restricted
// to its base interval [0, C - 3].
#include <Eigen/Core>

#include "marionette/math/curve_types.h"

namespace marionette {

// control:    #C by d control points (#C >= 4)
// u:          #U parameters in [0, C - 3]
// derivative: k >= 0, values are d^k f / du^k
// values:     #U by d output
template <typename T>
void bspline(const Eigen::Ref<const CurveRows<T>>& control, const Eigen::Ref<const CurveVector<T>>& u, int derivative,
             Eigen::Ref<CurveRows<T>> values);

// The same curve as cubic Bezier segments: segments is #4(C-3) by d, segment j
// on [j, j+1] (evaluate with bezier_spline(segments, 3, {}, ...)).
template <typename T>
void bspline_segments(const Eigen::Ref<const CurveRows<T>>& control, CurveRows<T>& segments);

}  // namespace marionette
