#pragma once
// Axis-angle <-> rotation matrix (Rodrigues; mathutils' Matrix.Rotation(angle,
// 3, axis) and Matrix.to_quaternion().to_axis_angle()).
#include <Eigen/Core>

#include <cmath>

#include "marionette/math/quat_axis_angle.h"
#include "marionette/math/quat_matrix.h"
#include "marionette/math/rotation_types.h"

namespace marionette {

// R = c I + s [k]x + (1 - c) k k^T, with 1 - c taken as s^2 / (1 + c) when
// c > 0 so that it keeps its relative precision for small angles.
//   axis   3, unit length (not checked here)
template <typename D>
Mat3<typename D::Scalar> axis_angle_to_matrix(const Eigen::MatrixBase<D>& axis,
                                              typename D::Scalar angle) {
  using T = typename D::Scalar;
  const T c = std::cos(angle), s = std::sin(angle);
  const T v = c > 0 ? s * s / (1 + c) : 1 - c;
  const T x = axis(0), y = axis(1), z = axis(2);
  Mat3<T> R;
  R << x * x * v + c, x * y * v - z * s, x * z * v + y * s,
       x * y * v + z * s, y * y * v + c, y * z * v - x * s,
       x * z * v - y * s, y * z * v + x * s, z * z * v + c;
  return R;
}

// The axis-angle of a rotation matrix, angle in [0, pi]. Taken through the unit
// quaternion with w >= 0, whose four-branch construction uses the largest
// diagonal entry (the symmetric part of R) near pi, where the textbook
// k = (R - R^T)^ / (2 sin theta) loses all precision, and gives the angle as
// 2 atan2(|v|, w), accurate near 0 and pi where acos((tr R - 1) / 2) is not.
// The identity gives axis (0, 1, 0).
//   R  3 by 3 rotation matrix (not checked here)
template <typename D>
AxisAngle<typename D::Scalar> matrix_to_axis_angle(const Eigen::MatrixBase<D>& R) {
  return quat_to_axis_angle(matrix_to_quat(R));
}

// ---- batches (validated) ------------------------------------------------------

//   axis   #N (or 1, for all) by 3 axes of any nonzero length (normalised here)
//   angle  #N (or 1) by 1 angles
//   R      #N by 9 output, row-major 3x3 per row
template <typename T>
void axis_angle_to_matrix(const Eigen::Ref<const RotationRows<T>>& axis,
                          const Eigen::Ref<const RotationRows<T>>& angle, Eigen::Ref<RotationRows<T>> R);

//   R      #N by 9 rotation matrices
//   axis   #N by 3 output unit axes; angle: #N by 1 output angles in [0, pi]
template <typename T>
void matrix_to_axis_angle(const Eigen::Ref<const RotationRows<T>>& R, Eigen::Ref<RotationRows<T>> axis,
                          Eigen::Ref<RotationRows<T>> angle);

}  // namespace marionette
