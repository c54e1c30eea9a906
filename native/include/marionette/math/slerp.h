#pragma once
// Spherical linear interpolation of unit quaternions, batched.
//
// Quaternions are rows (w, x, y, z), the order mathutils uses. The result
// follows the shorter of the two arcs: b is negated when a.b < 0, since b and
// -b are the same rotation. Angles are measured as Omega = 2 atan2(|a-b|, |a+b|)
// rather than acos(a.b), which keeps full precision at small angles; below
// sqrt(eps) the weights fall back to those of lerp (their difference is then
// O(Omega^2), under one ulp). u outside [0, 1] extrapolates along the same
// great circle (constant angular speed), which is legitimate and not rejected.
#include <Eigen/Core>
#include <string>

namespace marionette {

// Quaternion inputs whose norm differs from 1 by more than this are rejected
// (float32 round-off stays below 1e-6); the rest are treated as normalised.
inline constexpr double unit_quaternion_tolerance = 1e-4;

// Throw invalid_input naming `what` unless every row of Q is finite and of
// unit norm within unit_quaternion_tolerance.
//   Q  #Q by 4 quaternions (w, x, y, z)
template <typename T>
void require_unit_quaternions(const Eigen::Ref<const Eigen::Matrix<T, Eigen::Dynamic, 4, Eigen::RowMajor>>& Q,
                              const std::string& what);

// Slerp(a, b, u) = a sin((1-u) Omega) / sin Omega + b sin(u Omega) / sin Omega.
// Each input has either #N rows or a single row, which is used for every output row.
//   A  #N (or 1) by 4 unit quaternions, the value at u = 0
//   B  #N (or 1) by 4 unit quaternions, the value at u = 1
//   U  #N (or 1) interpolation parameters
//   Q  #N by 4 output unit quaternions (sized by the caller; #N = Q.rows())
template <typename T>
void slerp(const Eigen::Ref<const Eigen::Matrix<T, Eigen::Dynamic, 4, Eigen::RowMajor>>& A,
           const Eigen::Ref<const Eigen::Matrix<T, Eigen::Dynamic, 4, Eigen::RowMajor>>& B,
           const Eigen::Ref<const Eigen::Matrix<T, Eigen::Dynamic, 1>>& U,
           Eigen::Ref<Eigen::Matrix<T, Eigen::Dynamic, 4, Eigen::RowMajor>> Q);

}  // namespace marionette
