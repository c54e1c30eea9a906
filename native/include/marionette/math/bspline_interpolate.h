#pragma once
// Control points of the uniform cubic B-spline through given points.
#include <Eigen/Core>

#include "marionette/math/curve_types.h"

namespace marionette {

// points:  #P by d data points p_0..p_m (#P >= 2), interpolated at u = 0..m
// ends:    natural: f'' = 0 at both ends (c_0 - 2c_1 + c_2 = 0, alike at the end),
//          which gives c_1 = p_0 and c_(m+1) = p_m;
//          clamped: f'(0) = start_tangent, f'(m) = end_tangent (df/du, d-vectors;
//          ignored when natural), i.e. (c_2 - c_0) / 2 = start_tangent.
// control: output #(P+2) by d control points c_0..c_(m+2) (see bspline.h) with
//          (c_j + 4 c_(j+1) + c_(j+2)) / 6 = p_j, the 1-4-1 tridiagonal system.
// Both end rules give the unique C2 cubic interpolant with those end conditions:
// the same curve as hermite_spline() with the same ends on uniform knots.
template <typename T>
void bspline_interpolate(const Eigen::Ref<const CurveRows<T>>& points, SplineEnds ends,
                         const Eigen::Ref<const CurveVector<T>>& start_tangent,
                         const Eigen::Ref<const CurveVector<T>>& end_tangent, CurveRows<T>& control);

}  // namespace marionette
