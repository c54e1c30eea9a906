#pragma once
// IK along a target path (course notes, "Implementation steps": break the path
// into small segments Delta x and solve each from the last).
//
// Target k is approached from where the end effector ended for target k - 1 (for
// the first, from the pose angles0 puts it in) in equal sub-steps no longer than
// max_step, each solved by the chosen solver starting from the previous solution.
// Small steps keep a redundant chain on one branch of solutions, so consecutive
// poses differ by small angles and nothing flips between frames. The analytic limb
// solver needs no sub-steps: it starts each target from the last solution, which
// keeps the bend side and the Euler branch.
#include <Eigen/Core>

#include "marionette/ik/ccd.h"
#include "marionette/ik/chain.h"
#include "marionette/ik/jacobian_ik.h"
#include "marionette/ik/limb_ik.h"

namespace marionette::ik {

enum class TrajectorySolver { ccd, jacobian, limb };

template <typename T>
struct TrajectoryOptions {
  TrajectorySolver solver = TrajectorySolver::jacobian;
  T max_step = T(0.05);        // largest target move of a sub-step, fraction of the reach (> 0)
  CcdOptions<T> ccd;           // for TrajectorySolver::ccd
  JacobianOptions<T> jacobian; // for TrajectorySolver::jacobian (its method, damping, rest pull...)
  LimbOptions<T> limb;         // for TrajectorySolver::limb
  Rows3<T> poles;             // limb: 0 rows (no pole), 1 (for all targets) or #K by 3
};

template <typename T>
struct TrajectoryResult {
  Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> angles;  // #K by 3N
  Vector<T> error;                                     // #K end effector distances
  Eigen::VectorXi iterations;                          // #K, summed over the sub-steps
  Eigen::Array<bool, Eigen::Dynamic, 1> converged;     // #K
};

//   targets  #K by 3 chain-space targets, in order
//   angles0  #3N starting angles (empty: the rest pose)
template <typename T>
TrajectoryResult<T> follow_trajectory(const Chain<T>& chain, const Eigen::Ref<const Rows3<T>>& targets,
                                      const Eigen::Ref<const Vector<T>>& angles0,
                                      const TrajectoryOptions<T>& options = {});

}  // namespace marionette::ik
