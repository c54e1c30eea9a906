#pragma once
// Validity tests of rotation inputs, and the messages that reject bad input
// (as marionette::invalid_input, which Python sees as ValueError).
#include <Eigen/Core>
#include <Eigen/Geometry>  // cross

#include <algorithm>
#include <cstddef>
#include <limits>
#include <string>

#include "marionette/error.h"
#include "marionette/math/rotation_types.h"

namespace marionette {

// max(|R^T R - I|, |det R - 1|) of a 3x3 matrix; NaN when R is not finite.
template <typename D>
typename D::Scalar rotation_defect(const Eigen::MatrixBase<D>& R) {
  using T = typename D::Scalar;
  const Mat3<T> M = R;
  if (!M.allFinite()) return std::numeric_limits<T>::quiet_NaN();
  // R^T R is symmetric: its six distinct entries are the columns' dot products.
  T orthogonality = 0;
  for (int a = 0; a < 3; ++a)
    for (int b = a; b < 3; ++b)
      orthogonality = std::max(orthogonality, std::abs(M.col(a).dot(M.col(b)) - T(a == b)));
  const T det = M.col(0).cross(M.col(1)).dot(M.col(2));
  return std::max(orthogonality, std::abs(det - T(1)));
}

// | |q| - 1 |; NaN or inf when q is not finite.
template <typename D>
typename D::Scalar unit_defect(const Eigen::MatrixBase<D>& q) {
  using T = typename D::Scalar;
  return std::abs(q.norm() - T(1));
}

// What a kernel requires of each input item.
enum class RotationInput {
  finite,     // any finite numbers (angles, vectors, quaternions of any length)
  rotation,   // a 3x3 rotation matrix within rotation_tolerance
  unit_quat,  // a quaternion of unit length within rotation_tolerance
  nonzero,    // finite and not (nearly) zero: a quaternion to invert or normalise
  axis,       // a rotation axis: finite and not (nearly) zero, normalised by the kernel
};

template <RotationInput Kind, typename D>
bool valid_input(const Eigen::MatrixBase<D>& x) {
  using T = typename D::Scalar;
  if constexpr (Kind == RotationInput::rotation) return rotation_defect(x) <= rotation_tolerance<T>();
  else if constexpr (Kind == RotationInput::unit_quat) return unit_defect(x) <= rotation_tolerance<T>();
  else if constexpr (Kind == RotationInput::finite) return x.allFinite();
  else return x.allFinite() && x.norm() > min_axis_length<T>();  // false for NaN
}

// x with 3 significant digits, for messages.
std::string format_number(double x);

// Throw "<what>[n] <why>".
[[noreturn]] void reject_item(const char* what, std::ptrdiff_t n, const std::string& why);

// Throw the reason why item n of `what` failed valid_input<Kind>.
template <RotationInput Kind, typename D>
[[noreturn]] void reject_input(const char* what, std::ptrdiff_t n, const Eigen::MatrixBase<D>& x) {
  using T = typename D::Scalar;
  const std::string tolerance = format_number(double(rotation_tolerance<T>()));
  if (!x.allFinite()) reject_item(what, n, "contains NaN or infinite values");
  if constexpr (Kind == RotationInput::rotation)
    reject_item(what, n, "is not a rotation matrix: max(|R^T R - I|, |det R - 1|) = " +
                             format_number(double(rotation_defect(x))) + " exceeds the tolerance " +
                             tolerance);
  else if constexpr (Kind == RotationInput::unit_quat)
    reject_item(what, n, "is not a unit quaternion: |q| = " + format_number(double(x.norm())) +
                             " differs from 1 by more than " + tolerance + " (normalise it first)");
  else if constexpr (Kind == RotationInput::axis)
    reject_item(what, n, "has zero length: a rotation axis needs a direction");
  else
    reject_item(what, n, "is zero");
}

// Throw unless a batch is #rows by cols (rows < 0: any number of rows).
void require_batch_shape(const char* what, std::ptrdiff_t got_rows, std::ptrdiff_t got_cols,
                         std::ptrdiff_t rows, std::ptrdiff_t cols);

// The row count of a result combining batches of a and b rows, where a batch of
// one row applies to every row of the other; throws when they cannot combine.
std::ptrdiff_t broadcast_rows(const char* what, std::ptrdiff_t a, std::ptrdiff_t b);

}  // namespace marionette
