#pragma once
// Catmull-Rom splines: C1 piecewise cubics through points, with the tangent at
// each interior point the secant of its neighbours.
#include <Eigen/Core>

#include "marionette/math/curve_types.h"

namespace marionette {

// End tangents, with d_0 = (p_1 - p_0) / (t_1 - t_0) the first chord slope (alike at the end):
//   linear:  s_0 = d_0 (the notes' "s_0 = p_1 - p_0", divided by the knot spacing).
//   phantom: s_0 from the interior rule with the phantom point p_-1 = 2 p_0 - p_1
//            at the mirrored knot t_-1 = 2 t_0 - t_1. This reduces to d_0 again:
//            the two options of the notes are the same curve (kept for clarity).
//   natural: zero second derivative at the end, s_0 = (3 d_0 - s_1) / 2.
enum class CatmullRomEnds { linear, phantom, natural };

// points:   #P by d points p_0..p_m (#P >= 2)
// knots:    #P strictly increasing t_i, or empty for uniform t_i = i
// ends:     end tangent rule (above); with 2 points every rule gives the chord
// segments: output #4m by d cubic Bezier control points, segment i on [t_i, t_(i+1)]:
//   b0 = p_i, b3 = p_(i+1), b1 = b0 + s_i h_i / 3, b2 = b3 - s_(i+1) h_i / 3,
//   h_i = t_(i+1) - t_i, s_i = (p_(i+1) - p_(i-1)) / (t_(i+1) - t_(i-1)) = df/dt at t_i.
//   The factor h_i turns the t-derivative s into the u-derivative of the segment;
//   the notes' s/3 is the unit-spacing case h_i = 1.
// Evaluate with bezier_spline(segments, 3, knots, t, ...).
template <typename T>
void catmull_rom(const Eigen::Ref<const CurveRows<T>>& points, const Eigen::Ref<const CurveVector<T>>& knots,
                 CatmullRomEnds ends, CurveRows<T>& segments);

}  // namespace marionette
