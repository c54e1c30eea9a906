#pragma once
// Right-handed <-> left-handed frames, as in the course notes: the left-handed
// frame is the right-handed one with its Z axis mirrored, M = diag(1, 1, -1).
// Then
//   R_L = M R_R M      (rotation matrices; 4x4 transforms use diag(1, 1, -1, 1))
//   d_L = M d_R        (translations, positions, directions: z negated)
//   Euler: theta_x and theta_y negated, theta_z kept, in every order, since
//          M R_x(a) M = R_x(-a), M R_y(b) M = R_y(-b), M R_z(c) M = R_z(c)
//   quaternion (w, -x, -y, z): the axis k becomes -M k, the angle stays.
// M is its own inverse, so each function converts either way.
#include <Eigen/Core>

#include "marionette/math/rotation_types.h"

namespace marionette {

// M A M for a 3x3 rotation or a 4x4 transform: row and column 2 negated, (2, 2) kept.
template <typename D>
typename D::PlainObject flip_handedness_matrix(const Eigen::MatrixBase<D>& A) {
  typename D::PlainObject B = A;
  B.row(2) *= -1;
  B.col(2) *= -1;
  return B;
}

//   angles  3 angles about X, Y, Z (any order)
template <typename D>
Vec3<typename D::Scalar> flip_handedness_euler(const Eigen::MatrixBase<D>& angles) {
  return Vec3<typename D::Scalar>(-angles(0), -angles(1), angles(2));
}

//   v  3 translation, position or direction
template <typename D>
Vec3<typename D::Scalar> flip_handedness_vector(const Eigen::MatrixBase<D>& v) {
  return Vec3<typename D::Scalar>(v(0), v(1), -v(2));
}

//   q  4 (w, x, y, z)
template <typename D>
Quat<typename D::Scalar> flip_handedness_quat(const Eigen::MatrixBase<D>& q) {
  return Quat<typename D::Scalar>(q(0), -q(1), -q(2), q(3));
}

// ---- batches (inputs must be finite) ----------------------------------------

//   A    #N by 9 (3x3 matrices) or #N by 16 (4x4 transforms), row-major per row
//   out  same shape as A
template <typename T>
void flip_handedness_matrix(const Eigen::Ref<const RotationRows<T>>& A, Eigen::Ref<RotationRows<T>> out);

//   angles  #N by 3; out: #N by 3
template <typename T>
void flip_handedness_euler(const Eigen::Ref<const RotationRows<T>>& angles, Eigen::Ref<RotationRows<T>> out);

//   v  #N by 3; out: #N by 3
template <typename T>
void flip_handedness_vector(const Eigen::Ref<const RotationRows<T>>& v, Eigen::Ref<RotationRows<T>> out);

//   q  #N by 4; out: #N by 4
template <typename T>
void flip_handedness_quat(const Eigen::Ref<const RotationRows<T>>& q, Eigen::Ref<RotationRows<T>> out);

}  // namespace marionette
