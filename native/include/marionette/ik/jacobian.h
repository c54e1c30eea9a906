#pragma once
// The Jacobian of the end effector with respect to the joint angles.
#include <Eigen/Core>
#include <Eigen/Geometry>  // cross

#include "marionette/ik/chain.h"
#include "marionette/ik/forward_kinematics.h"

namespace marionette::ik {

// Column k of J is d(end effector)/d(angle k) = a_k x (end - p_i), with a_k the
// chain-space axis of DOF k (Pose::axes) and p_i its bone's joint; with orientation,
// rows 3..5 are a_k, the angular velocity of the last bone's frame per unit angle.
// Locks, limits and stiffness do not enter: J is the derivative of forward_kinematics.
//   pose  a posed chain (forward_kinematics)
//   J     3 (6 with orientation) by #3N output
template <typename T, typename D>
void jacobian(const Pose<T>& pose, bool orientation, const Eigen::MatrixBase<D>& J_out) {
  auto& J = const_cast<Eigen::MatrixBase<D>&>(J_out);  // Eigen's idiom for writable expressions
  const Eigen::Index dofs = pose.axes.cols();
  const Vec3<T> end = pose.end();
  for (Eigen::Index k = 0; k < dofs; ++k) {
    const Vec3<T> a = pose.axes.col(k);
    J.col(k).template head<3>() = a.cross(end - pose.joints.col(k / 3));
    if (orientation) J.col(k).template tail<3>() = a;
  }
}

// The same from joint angles (validated).
//   angles  #3N joint angles
//   J       3 (6 with orientation) by #3N output
template <typename T>
void jacobian(const Chain<T>& chain, const Eigen::Ref<const Vector<T>>& angles, bool orientation,
              Eigen::Ref<Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic>> J);

}  // namespace marionette::ik
