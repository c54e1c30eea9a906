#pragma once
// Analytic two-bone limb IK (an arm or a leg): exact in one step.
//
// Bone 0 is the upper bone, bone 1 the lower. The middle joint is a hinge about
// bone 1's local bend axis (X, as Blender's knees and elbows, or Z); its other two
// angles are set to 0. With a = the middle joint in bone 0's frame (its tail plus
// bone 1's rest offset) and c(theta) the lower bone, the law of cosines
//   |a + c(theta)|^2 = |a|^2 + l^2 + 2 l rho cos(theta - phi) = |target - root|^2
// gives the bend theta = phi +- acos(kappa); for the usual connected straight limb
// (rho = |a|, phi = 0) that is the textbook interior angle at the middle joint.
// kappa is clamped to [-1, 1]: a target out of reach straightens the limb toward
// it, one too near folds it (no NaN, also for a fully folded limb with equal
// lengths). The bend side keeps that of the start pose, else that of the rest pose,
// else theta > phi. The upper bone then turns so that the root-to-end line points
// at the target and the middle joint lies in the plane through root, target and
// pole, on the pole's side (the plane turned by pole_angle about the root-target
// line, as Blender's pole angle). Degenerate cases are settled deterministically
// from the start pose: a target at the root keeps the start pose's root-to-end
// direction, a missing pole or one on the root-target line the start pose's bend
// plane.
// Locked DOFs are then put back to their start values and limits clamp: the result
// is exact only while no lock or limit interferes, and error reports what it is.
#include <Eigen/Core>

#include <optional>

#include "marionette/ik/chain.h"
#include "marionette/ik/solve_result.h"

namespace marionette::ik {

template <typename T>
struct LimbOptions {
  int bend_axis = 0;       // the middle joint's hinge axis: 0 (X) or 2 (Z)
  T pole_angle = 0;        // radians, about the root-to-target line
  T tolerance = T(1e-4);   // converged when the end effector is this close
};

// Solve a 2-bone chain for its end effector to reach `target`.
//   target   3 chain-space position
//   pole     3 chain-space point that the middle joint bends toward, if any
//   angles0  6 starting angles (empty: the rest pose)
template <typename T>
SolveResult<T> limb_ik(const Chain<T>& chain, const Vec3<T>& target, const std::optional<Vec3<T>>& pole,
                       const Eigen::Ref<const Vector<T>>& angles0, const LimbOptions<T>& options = {});

}  // namespace marionette::ik
