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
// the same rotation). The course notes' four branches, branch-free: every entry
// of K = 4 q q^T is linear in R (K_ww = 1 + tr, K_xx = 1 + 2 R00 - tr, K_wx =
// R21 - R12, K_xy = R01 + R10, ...), so the row of K with the largest diagonal
// (Shepperd's choice, never below 1) is q scaled by 4 q_p: normalising it gives
// q with no small divisor near any angle. The normalisation also absorbs a
// slightly non-orthonormal R.
//   R  3 by 3 rotation matrix (not checked here)
template <typename D>
Quat<typename D::Scalar> matrix_to_quat(const Eigen::MatrixBase<D>& R) {
  using T = typename D::Scalar;
  const T trace = R(0, 0) + R(1, 1) + R(2, 2);
  const T ww = 1 + trace, xx = 1 + 2 * R(0, 0) - trace, yy = 1 + 2 * R(1, 1) - trace, zz = 1 + 2 * R(2, 2) - trace;
  const T wx = R(2, 1) - R(1, 2), wy = R(0, 2) - R(2, 0), wz = R(1, 0) - R(0, 1);
  const T xy = R(0, 1) + R(1, 0), xz = R(0, 2) + R(2, 0), yz = R(1, 2) + R(2, 1);
  const bool w_max = ww >= xx && ww >= yy && ww >= zz;
  const bool x_max = !w_max && xx >= yy && xx >= zz;
  const bool y_max = !w_max && !x_max && yy >= zz;
  Quat<T> row;  // selects, not branches: the choice is unpredictable for random rotations
  row(0) = w_max ? ww : x_max ? wx : y_max ? wy : wz;
  row(1) = w_max ? wx : x_max ? xx : y_max ? xy : xz;
  row(2) = w_max ? wy : x_max ? xy : y_max ? yy : yz;
  row(3) = w_max ? wz : x_max ? xz : y_max ? yz : zz;
  const T scale = (row(0) < 0 ? T(-1) : T(1)) / row.norm();
  return row * scale;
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
