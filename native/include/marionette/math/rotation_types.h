#pragma once
// Types and tolerances shared by the rotation headers.
//
// Conventions (those of Blender's mathutils):
//   - right-handed frame, column vectors: a rotation matrix R maps v to R v;
//   - quaternions are (w, x, y, z), w the scalar part;
//   - Euler angles are always stored (about X, about Y, about Z), whatever the
//     order; the order only says which rotation is applied first.
// A batch holds one item per row, row-major: #N by 3 angles or vectors, #N by 4
// quaternions, #N by 9 matrices (each row one row-major 3x3), so a C-contiguous
// numpy array of shape (N, 3, 3) is viewed without a copy.
#include <Eigen/Core>

#include <cmath>
#include <limits>
#include <type_traits>

namespace marionette {

template <typename T>
using Vec3 = Eigen::Matrix<T, 3, 1>;
template <typename T>
using Mat3 = Eigen::Matrix<T, 3, 3>;
// (w, x, y, z)
template <typename T>
using Quat = Eigen::Matrix<T, 4, 1>;
// #N by k items, one per row.
template <typename T>
using RotationRows = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// How far from a rotation an input "rotation" may be: max |R^T R - I| and
// |det R - 1| for a matrix, | |q| - 1 | for a unit quaternion. float64 arrays in
// Blender often carry float32-rounded data (np.array(mathutils.Matrix) is
// float64), whose defect is a few 1e-7, hence 1e-5 rather than nearer eps.
template <typename T>
constexpr T rotation_tolerance() {
  return std::is_same_v<T, float> ? T(1e-4) : T(1e-5);
}

// Below this |cos| of the middle Euler angle the matrix is taken as gimbal
// locked (Blender uses the same 16 eps in float).
template <typename T>
constexpr T gimbal_tolerance() {
  return T(16) * std::numeric_limits<T>::epsilon();
}

// Axes no longer than this are rejected as zero: below it |axis|^2 is subnormal
// and normalising it loses precision.
template <typename T>
T min_axis_length() {
  return std::sqrt(std::numeric_limits<T>::min());
}

template <typename T>
constexpr T pi_v = T(3.14159265358979323846264338327950288);

// x wrapped to (-pi, pi]; valid for x in (-3 pi, 3 pi], which is all the callers produce.
template <typename T>
T wrap_angle(T x) {
  if (x > pi_v<T>) return x - 2 * pi_v<T>;
  if (x <= -pi_v<T>) return x + 2 * pi_v<T>;
  return x;
}

}  // namespace marionette
