#pragma once
// Cyclic coordinate descent (Wang & Chen 1991; Welman 1993, "Inverse kinematics
// and geometric constraints for articulated figure manipulation").
//
// One iteration sweeps the joints from the tip to the root. A joint with no lock,
// limit or stiffness takes the ball step: the rotation about u x v by
// atan2(|u x v|, u.v) that turns u = end - joint onto v = target - joint. Any other
// joint takes one hinge step per free DOF (y, then z, then x: in that order every
// DOF's axis stays valid while the joint turns): the angle about the DOF's axis a
// that best aligns u and v projected on the plane normal to a, which is
// atan2(a.(u x v), u.v - (a.u)(a.v)), or, when that lies outside the DOF's limits,
// the allowed angle nearest to it on the circle (the exact minimiser over the
// interval: a knee limited to [-2.8, 0.5] asked for 3.0 goes to -2.8, not 0.5).
// Hinge steps are scaled by (1 - stiffness). Each step is damped to at most
// max_angle, and steps below min_angle are skipped (the small-angle shortcut).
// A sweep costs O(N): only the end effector moves while the sweep runs, and the
// chain is posed again between sweeps.
#include <Eigen/Core>

#include "marionette/ik/chain.h"
#include "marionette/ik/solve_result.h"

namespace marionette::ik {

template <typename T>
struct CcdOptions {
  int max_iterations = 100;    // sweeps, tip to root
  T tolerance = T(1e-4);       // stop once the end effector is this close to the target (chain-space units)
  T max_angle = T(0.5);        // damping: largest rotation of one step, radians (> 0)
  T min_angle = T(1e-9);       // steps below this angle are skipped, radians (>= 0)
  bool ball_joints = true;     // free joints take the ball step (false: hinge steps everywhere)
};

// Solve for the end effector to reach `target`.
//   target   3 chain-space position
//   angles0  #3N starting angles (empty: the rest pose); locked DOFs keep their values,
//            the others are first clamped to their limits
// The sweeps stop at the tolerance, after max_iterations, or when a whole sweep moves nothing.
template <typename T>
SolveResult<T> ccd(const Chain<T>& chain, const Vec3<T>& target, const Eigen::Ref<const Vector<T>>& angles0,
                   const CcdOptions<T>& options = {});

}  // namespace marionette::ik
