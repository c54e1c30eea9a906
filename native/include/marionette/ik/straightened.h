#pragma once
// The chain straightened toward a point: every bone in turn, root first, pointed from
// its head at the point without twist. For a point out of reach that is the best pose
// there is (connected chains: every joint on the root-point line), and the start the
// iterative solvers need there, since they crawl out of the singular straight pose only
// slowly.
#include <Eigen/Core>

#include "marionette/ik/chain.h"

namespace marionette::ik {

// Bone i's direction R e_y = v (v the unit vector to the point in the bone's frame
// before its joint) with R = Rx(x) Rz(z): x = atan2(v_z, v_y), z = -asin(v_x), y = 0.
// Later bones hang from the bones so turned; locked DOFs are then set to 0 (their rest
// value). A point on a bone's head leaves that bone at 0.
//   target  3 chain-space point
// Returns #3N joint angles.
template <typename T>
Vector<T> straightened(const Chain<T>& chain, const Vec3<T>& target);

}  // namespace marionette::ik
