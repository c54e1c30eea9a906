#pragma once
// Quaternion algebra on (w, x, y, z): the Hamilton product, conjugate, inverse,
// normalisation and the rotation of a vector (mathutils' Quaternion @ Quaternion,
// .conjugated(), .inverted(), .normalized(), Quaternion @ Vector).
#include <Eigen/Core>
#include <Eigen/Geometry>  // cross

#include "marionette/math/rotation_types.h"

namespace marionette {

// a b = (a0 b0 - a.b, a0 b + b0 a + a x b): the rotation b, then a.
//   a, b  4 (w, x, y, z), any length
template <typename DA, typename DB>
Quat<typename DA::Scalar> quat_multiply(const Eigen::MatrixBase<DA>& a, const Eigen::MatrixBase<DB>& b) {
  using T = typename DA::Scalar;
  return Quat<T>(a(0) * b(0) - a(1) * b(1) - a(2) * b(2) - a(3) * b(3),
                 a(0) * b(1) + a(1) * b(0) + a(2) * b(3) - a(3) * b(2),
                 a(0) * b(2) - a(1) * b(3) + a(2) * b(0) + a(3) * b(1),
                 a(0) * b(3) + a(1) * b(2) - a(2) * b(1) + a(3) * b(0));
}

// q* = (w, -x, -y, -z), the inverse rotation of a unit quaternion.
template <typename D>
Quat<typename D::Scalar> quat_conjugate(const Eigen::MatrixBase<D>& q) {
  return Quat<typename D::Scalar>(q(0), -q(1), -q(2), -q(3));
}

// q^-1 = q* / |q|^2, for any nonzero q (not checked here).
template <typename D>
Quat<typename D::Scalar> quat_inverse(const Eigen::MatrixBase<D>& q) {
  return quat_conjugate(q) / q.squaredNorm();
}

// q / |q|, for any nonzero q (not checked here).
template <typename D>
Quat<typename D::Scalar> quat_normalize(const Eigen::MatrixBase<D>& q) {
  return q / q.norm();
}

// The vector part of q (0, v) q*, for a unit q: with u the vector part of q and
// t = 2 u x v, it is v + w t + u x t (15 multiplies instead of two products).
//   q  4 (w, x, y, z), unit length (not checked here)
//   v  3 vector
template <typename DQ, typename DV>
Vec3<typename DQ::Scalar> quat_rotate(const Eigen::MatrixBase<DQ>& q, const Eigen::MatrixBase<DV>& v) {
  using T = typename DQ::Scalar;
  const Vec3<T> u = q.template tail<3>();
  const Vec3<T> t = 2 * u.cross(Vec3<T>(v));
  return Vec3<T>(v) + q(0) * t + u.cross(t);
}

// ---- batches (validated) ------------------------------------------------------
// Binary kernels take #N rows for each input, or one row that applies to all.

//   a, b  #N (or 1) by 4 quaternions, any length; out: #N by 4
template <typename T>
void quat_multiply(const Eigen::Ref<const RotationRows<T>>& a, const Eigen::Ref<const RotationRows<T>>& b,
                   Eigen::Ref<RotationRows<T>> out);

//   q  #N by 4 quaternions, any length; out: #N by 4
template <typename T>
void quat_conjugate(const Eigen::Ref<const RotationRows<T>>& q, Eigen::Ref<RotationRows<T>> out);

//   q  #N by 4 nonzero quaternions; out: #N by 4
template <typename T>
void quat_inverse(const Eigen::Ref<const RotationRows<T>>& q, Eigen::Ref<RotationRows<T>> out);

//   q  #N by 4 nonzero quaternions; out: #N by 4 unit quaternions
template <typename T>
void quat_normalize(const Eigen::Ref<const RotationRows<T>>& q, Eigen::Ref<RotationRows<T>> out);

//   q  #N (or 1) by 4 unit quaternions; v: #N (or 1) by 3 vectors; out: #N by 3
template <typename T>
void quat_rotate(const Eigen::Ref<const RotationRows<T>>& q, const Eigen::Ref<const RotationRows<T>>& v,
                 Eigen::Ref<RotationRows<T>> out);

}  // namespace marionette
