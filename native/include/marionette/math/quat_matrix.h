#pragma once
// Unit quaternion <-> rotation matrix (mathutils' Quaternion.to_matrix() and
// Matrix.to_quaternion()). Quaternions are (w, x, y, z).
#include <Eigen/Core>

#include <cmath>

#include "marionette/math/rotation_types.h"

namespace marionette {

// The rotation matrix of a unit quaternion.
//   q  4 (w, x, y, z), unit length (not checked here)
template <typename D>
Mat3<typename D::Scalar> quat_to_matrix(const Eigen::MatrixBase<D>& q) {
  using T = typename D::Scalar;
  const T w = q(0), x = q(1), y = q(2), z = q(3);
  const T xx = 2 * x * x, yy = 2 * y * y, zz = 2 * z * z;
  const T xy = 2 * x * y, xz = 2 * x * z, yz = 2 * y * z;
  const T wx = 2 * w * x, wy = 2 * w * y, wz = 2 * w * z;
  Mat3<T> R;
  R << 1 - yy - zz, xy - wz, xz + wy,
       xy + wz, 1 - xx - zz, yz - wx,
       xz - wy, yz + wx, 1 - xx - yy;
  return R;
}

// The unit quaternion of a rotation matrix, with w >= 0 (of q and -q, which are
// the same rotation). Four branches: the trace when it is positive (then
// 4 w^2 = 1 + trace > 1), else the largest diagonal entry, so that the divisor
// S (4 times the largest component) is never small. The result is normalised,
// which absorbs a slightly non-orthonormal R.
//   R  3 by 3 rotation matrix (not checked here)
template <typename D>
Quat<typename D::Scalar> matrix_to_quat(const Eigen::MatrixBase<D>& R) {
  using T = typename D::Scalar;
  const T trace = R(0, 0) + R(1, 1) + R(2, 2);
  Quat<T> q;
  if (trace > 0) {
    const T S = 2 * std::sqrt(trace + 1);  // 4 w
    q << S / 4, (R(2, 1) - R(1, 2)) / S, (R(0, 2) - R(2, 0)) / S, (R(1, 0) - R(0, 1)) / S;
  } else if (R(0, 0) > R(1, 1) && R(0, 0) > R(2, 2)) {
    const T S = 2 * std::sqrt(1 + R(0, 0) - R(1, 1) - R(2, 2));  // 4 x
    q << (R(2, 1) - R(1, 2)) / S, S / 4, (R(0, 1) + R(1, 0)) / S, (R(0, 2) + R(2, 0)) / S;
  } else if (R(1, 1) > R(2, 2)) {
    const T S = 2 * std::sqrt(1 + R(1, 1) - R(0, 0) - R(2, 2));  // 4 y
    q << (R(0, 2) - R(2, 0)) / S, (R(0, 1) + R(1, 0)) / S, S / 4, (R(1, 2) + R(2, 1)) / S;
  } else {
    const T S = 2 * std::sqrt(1 + R(2, 2) - R(0, 0) - R(1, 1));  // 4 z
    q << (R(1, 0) - R(0, 1)) / S, (R(0, 2) + R(2, 0)) / S, (R(1, 2) + R(2, 1)) / S, S / 4;
  }
  return (q(0) < 0 ? -q : q) / q.norm();
}

// ---- batches (validated) ------------------------------------------------------

//   q  #N by 4 unit quaternions (| |q| - 1 | <= rotation_tolerance; not renormalised)
//   R  #N by 9 output, row-major 3x3 per row
template <typename T>
void quat_to_matrix(const Eigen::Ref<const RotationRows<T>>& q, Eigen::Ref<RotationRows<T>> R);

//   R  #N by 9 rotation matrices
//   q  #N by 4 output unit quaternions, w >= 0
template <typename T>
void matrix_to_quat(const Eigen::Ref<const RotationRows<T>>& R, Eigen::Ref<RotationRows<T>> q);

}  // namespace marionette
