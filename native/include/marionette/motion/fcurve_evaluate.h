#pragma once
// Evaluate many Blender F-curves (Bezier keys) at shared times, as Blender's
// fcurve.evaluate does (fcurve.cc, 3.4): a time within 1e-4 of a key gives the
// key's value; on a BEZIER segment a handle longer in time than the segment is first
// shortened to it (BKE_fcurve_correct_bezpart), then x(u) = t is solved for
// the Bezier parameter u and y(u) returned; LINEAR and CONSTANT segments as named.
// Outside the keys: CONSTANT extrapolation holds the end value; LINEAR continues
// along the end key's handle (BEZIER end key) or its segment (LINEAR end key).
// Computed in double (Blender: float), so results agree to float precision.
#include <Eigen/Core>

namespace marionette {

// Channel c's keys are rows starts(c) .. starts(c+1)-1 of the key arrays.
// Inputs:
//   starts         #C+1 non-decreasing row offsets, starts(0) = 0, starts(#C) = #K;
//                  each channel has at least one key
//   co             #K by 2 key (time, value), times non-decreasing within a channel
//   handle_left    #K by 2 left handles (time, value)
//   handle_right   #K by 2 right handles
//   interpolation  #K per key (of the segment that starts there): 0 CONSTANT,
//                  1 LINEAR, 2 BEZIER (Blender's enum values; easings are refused)
//   extrapolation  #C per channel: 0 CONSTANT, 1 LINEAR
//   t              #S evaluation times, finite
// Outputs:
//   Y              #S by #C values
//   D              #S by #C slopes dy/dt (0 on constant parts; a key's own time
//                  takes the slope of the segment that starts there)
// Throws marionette::invalid_input otherwise.
void fcurve_evaluate(const Eigen::Ref<const Eigen::VectorXi>& starts,
                     const Eigen::Ref<const Eigen::Matrix<double, Eigen::Dynamic, 2, Eigen::RowMajor>>& co,
                     const Eigen::Ref<const Eigen::Matrix<double, Eigen::Dynamic, 2, Eigen::RowMajor>>& handle_left,
                     const Eigen::Ref<const Eigen::Matrix<double, Eigen::Dynamic, 2, Eigen::RowMajor>>& handle_right,
                     const Eigen::Ref<const Eigen::VectorXi>& interpolation,
                     const Eigen::Ref<const Eigen::VectorXi>& extrapolation,
                     const Eigen::Ref<const Eigen::VectorXd>& t,
                     Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>& Y,
                     Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>& D);

}  // namespace marionette
