#pragma once
// Every joint's world position on every frame, by take.h's forward kinematics
// local_j = T(t_j) * C_j * R_j * C_j^-1, world_j = world_parent(j) * local_j, in the
// take's own axes and units (frames in parallel).
#include <Eigen/Core>

#include "marionette/mocap/take.h"

namespace marionette {

//   t    a take (check_take'd: throws invalid_input when inconsistent)
//   out  #frames * J by 3 (sized by the caller): row f * J + j is joint j on frame f
void take_world_positions(const take& t, Eigen::Ref<take::Rows3d> out);

}  // namespace marionette
