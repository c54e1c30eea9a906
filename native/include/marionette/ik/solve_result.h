#pragma once
// What every IK solver returns.
#include <Eigen/Core>

#include "marionette/ik/chain.h"

namespace marionette::ik {

template <typename T>
struct SolveResult {
  Vector<T> angles;  // #3N joint angles (x, y, z per bone), radians, relative to rest
  Eigen::Matrix<T, Eigen::Dynamic, 4, Eigen::RowMajor> rotations;  // #N by 4 joint quaternions (w, x, y, z)
  T error = 0;              // distance from the end effector to the target (chain-space units)
  T orientation_error = 0;  // angle (radians) to the target rotation; 0 without one
  int iterations = 0;       // solver iterations (CCD: sweeps over the chain) used
  bool converged = false;   // error (and orientation_error) within the tolerance
};

}  // namespace marionette::ik
