#pragma once
// A joint's rotation from its three angles, and back.
//
// R = Rx(x) Rz(z) Ry(y): the twist about the bone's own Y applies first, then the
// swing about Z and then X (all about the bone's rest axes). That is Blender's
// Euler order 'YZX', so pose_bone.rotation_euler = (x, y, z) with rotation_mode
// 'YZX' reproduces it exactly; joint_quaternion gives the same rotation as
// (w, x, y, z) for rotation_mode 'QUATERNION'. The bone's direction R e_y depends on
// x and z only. Gimbal lock is at z = +-pi/2 (the bone swung onto its X axis).
#include <Eigen/Core>

#include <cmath>

#include "marionette/ik/chain.h"
#include "marionette/math/euler_matrix.h"
#include "marionette/math/quaternion.h"

namespace marionette::ik {

// The rotation matrix of one joint.
//   angles  3: (x, y, z) radians
template <typename D>
Mat3<typename D::Scalar> joint_rotation(const Eigen::MatrixBase<D>& angles) {
  return euler_to_matrix(angles, EulerOrder::YZX);
}

// The joint quaternion qx qz qy from the cosines and sines of the half angles.
template <typename T>
Quat<T> joint_quaternion_of_halves(T cx, T sx, T cy, T sy, T cz, T sz) {
  return quat_multiply(Quat<T>(cx, sx, 0, 0), quat_multiply(Quat<T>(cz, 0, 0, sz), Quat<T>(cy, 0, sy, 0)));
}

// The unit quaternion (w, x, y, z) of joint_rotation(angles): qx qz qy.
template <typename D>
Quat<typename D::Scalar> joint_quaternion(const Eigen::MatrixBase<D>& angles) {
  using T = typename D::Scalar;
  const T x = angles(0) / 2, y = angles(1) / 2, z = angles(2) / 2;
  return joint_quaternion_of_halves(std::cos(x), std::sin(x), std::cos(y), std::sin(y), std::cos(z), std::sin(z));
}

// The joint angles of rotation R nearest to `previous` (each angle within pi of it,
// of the two Euler solutions the closer one), so that a solver's angles stay
// continuous; at gimbal lock (z = +-pi/2) x keeps previous's value.
//   R         3 by 3 rotation
//   previous  3 angles (x, y, z)
template <typename D, typename E>
Vec3<typename D::Scalar> joint_angles(const Eigen::MatrixBase<D>& R, const Eigen::MatrixBase<E>& previous) {
  return matrix_to_euler_compatible(R, EulerOrder::YZX, previous);
}

// The joint quaternion of every bone.
//   angles     #3N joint angles
//   rotations  #N by 4 output (w, x, y, z)
template <typename T>
void joint_quaternions(const Eigen::Ref<const Vector<T>>& angles,
                       Eigen::Ref<Eigen::Matrix<T, Eigen::Dynamic, 4, Eigen::RowMajor>> rotations);

}  // namespace marionette::ik
