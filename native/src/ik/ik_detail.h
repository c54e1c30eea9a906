#pragma once
// Shared by the IK solvers (not installed): unvalidated forward kinematics for
// inner loops, limits, and the checks and result every solver has in common.
#include <Eigen/Core>

#include <algorithm>
#include <string>

#include "marionette/error.h"
#include "marionette/ik/chain.h"
#include "marionette/ik/forward_kinematics.h"
#include "marionette/ik/solve_result.h"

namespace marionette::ik {

// Solvers validate on every call: a literal message costs nothing until it is thrown
// (marionette::require takes a std::string, built on every call).
inline void require(bool condition, const char* message) {
  if (!condition) throw invalid_input(message);
}
using marionette::require;

}  // namespace marionette::ik

namespace marionette::ik::detail {

// forward_kinematics without validation (the caller validated chain and angles).
template <typename T>
void pose_chain(const Chain<T>& chain, const Eigen::Ref<const Vector<T>>& angles, Pose<T>& pose);

// Throw unless angles holds #3N finite values.
template <typename T>
void require_angles(const Chain<T>& chain, const Eigen::Ref<const Vector<T>>& angles, const char* what);

// Throw unless the point is finite.
template <typename T>
void require_point(const Vec3<T>& p, const char* what) {
  if (!p.allFinite()) throw invalid_input(std::string(what) + " contains NaN or infinite values");
}

// DOF k's value clamped to its limits (locked DOFs are left where they are).
template <typename T>
T clamp_dof(const Chain<T>& chain, Eigen::Index k, T value) {
  if (chain.locked(k) || !chain.limited(k)) return value;
  return std::clamp(value, chain.min(k), chain.max(k));
}

// Validated starting angles (zeros, the rest pose, when angles0 is empty), clamped to the limits.
template <typename T>
Vector<T> start_angles(const Chain<T>& chain, const Eigen::Ref<const Vector<T>>& angles0);

// The result for final angles: error by forward kinematics, joint quaternions,
// converged = error <= tolerance. posed: pose already holds the chain at angles.
template <typename T>
SolveResult<T> finish(const Chain<T>& chain, const Vector<T>& angles, const Vec3<T>& target, T tolerance,
                      int iterations, Pose<T>& pose, bool posed = false);

}  // namespace marionette::ik::detail
