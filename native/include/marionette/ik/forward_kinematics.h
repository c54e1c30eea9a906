#pragma once
// Forward kinematics of an IK chain (conventions in chain.h): the chain-space
// frames of the posed bones, their joints, the end effector and the world axes
// about which each DOF turns.
#include <Eigen/Core>

#include <vector>

#include "marionette/ik/chain.h"

namespace marionette::ik {

template <typename T>
struct Pose {
  Eigen::Matrix<T, 3, Eigen::Dynamic> joints;  // 3 by N+1: bone heads (joints), then the end effector
  Eigen::Matrix<T, 3, Eigen::Dynamic> axes;    // 3 by 3N: chain-space unit axis of each DOF
  std::vector<Mat3<T>> frames;                 // #N chain-space rotations of the posed bones

  Vec3<T> end() const { return joints.col(joints.cols() - 1); }
};

// Pose the chain. With R = Rx Rz Ry (joint_rotation.h) and F the bone's frame
// before its own joint rotation, the DOF axes are F e_x (x), F Rx e_z (z) and the
// posed bone's Y axis (y): the instantaneous axes, so that d(end)/d(angle k) =
// axes_k x (end - joint), and the Jacobian needs nothing more.
//   angles  #3N joint angles (radians)
//   pose    output; resized on first use, then reused without allocation
template <typename T>
void forward_kinematics(const Chain<T>& chain, const Eigen::Ref<const Vector<T>>& angles, Pose<T>& pose);

// The joint positions alone.
//   angles     #3N joint angles
//   positions  #(N+1) by 3 output: bone heads, then the end effector
template <typename T>
void forward_kinematics(const Chain<T>& chain, const Eigen::Ref<const Vector<T>>& angles,
                        Eigen::Ref<Rows3<T>> positions);

}  // namespace marionette::ik
