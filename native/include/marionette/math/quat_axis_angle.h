#pragma once
// Unit quaternion <-> axis-angle: Q = (cos(theta/2), n sin(theta/2)), as
// mathutils' Quaternion(axis, angle) and Quaternion.to_axis_angle().
#include <Eigen/Core>

#include <cmath>

#include "marionette/math/rotation_types.h"

namespace marionette {

template <typename T>
struct AxisAngle {
  Vec3<T> axis;  // unit length
  T angle;       // radians
};

// The axis-angle of a unit quaternion, angle = 2 atan2(|v|, w) in [0, 2 pi]
// (v the vector part): q and -q give theta and 2 pi - theta about the same axis,
// so axis_angle_to_quat gives back q itself, not -q. atan2 keeps full precision
// near 0 and pi where acos(w) does not. Without a vector part (q = +-1) the axis
// is (0, 1, 0), Blender's default axis.
//   q  4 (w, x, y, z), unit length (not checked here; a scale does not matter)
template <typename D>
AxisAngle<typename D::Scalar> quat_to_axis_angle(const Eigen::MatrixBase<D>& q) {
  using T = typename D::Scalar;
  const Vec3<T> v = q.template tail<3>();
  const T s = v.norm();
  return {s > 0 ? Vec3<T>(v / s) : Vec3<T>::UnitY(), 2 * std::atan2(s, q(0))};
}

// The unit quaternion of a rotation by `angle` about `axis`.
//   axis   3, unit length (not checked here)
template <typename D>
Quat<typename D::Scalar> axis_angle_to_quat(const Eigen::MatrixBase<D>& axis, typename D::Scalar angle) {
  using T = typename D::Scalar;
  const T half = angle / 2, s = std::sin(half);
  return Quat<T>(std::cos(half), s * axis(0), s * axis(1), s * axis(2));
}

// ---- batches (validated) ------------------------------------------------------

//   q      #N by 4 unit quaternions
//   axis   #N by 3 output unit axes; angle: #N by 1 output angles in [0, 2 pi]
template <typename T>
void quat_to_axis_angle(const Eigen::Ref<const RotationRows<T>>& q, Eigen::Ref<RotationRows<T>> axis,
                        Eigen::Ref<RotationRows<T>> angle);

//   axis   #N (or 1, for all) by 3 axes of any nonzero length (normalised here)
//   angle  #N (or 1) by 1 angles
//   q      #N by 4 output unit quaternions
template <typename T>
void axis_angle_to_quat(const Eigen::Ref<const RotationRows<T>>& axis,
                        const Eigen::Ref<const RotationRows<T>>& angle, Eigen::Ref<RotationRows<T>> q);

}  // namespace marionette
