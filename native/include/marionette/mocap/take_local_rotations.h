#pragma once
// Every joint's local rotation on every frame: C_j R_j(f) C_j^-1 of take.h, as a
// unit quaternion (w, x, y, z). R_j is the product of the joint's rotation
// channels' half-angle quaternions in file order, with no sign flipping, so a
// smooth channel track gives a continuous quaternion track.
#include <Eigen/Core>

#include "marionette/mocap/take.h"

namespace marionette {

//   t    a take (check_take'd: throws invalid_input when inconsistent)
//   out  #frames * J by 4 (sized by the caller): row f * J + j is joint j on frame f
void take_local_rotations(const take& t, Eigen::Ref<take::Rows4d> out);

}  // namespace marionette
