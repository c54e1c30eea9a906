#pragma once
// Dynamic time warping of two motions on a pose distance: the monotone pairing
// of frames (i, j), from (0, 0) to (#A-1, #B-1), in steps (1,0), (0,1) or (1,1),
// whose sum of Euclidean distances |A_i - B_j| between pose rows is least
// (rows are e.g. every joint's position, flattened). From the pairing, the warp
// curve tau(i) = mean of the j paired with frame i: non-decreasing, so blending
// A with B(tau) keeps their phases (feet) together. O(#A #B) time; the pose
// distances come from blocks of A B^T, the back-pointers take #A #B bytes.
#include <Eigen/Core>

namespace marionette {

// Inputs:
//   A       #A by D poses (row-major), finite, #A >= 1
//   B       #B by D poses, the same D, finite, #B >= 1
// Outputs:
//   path    #P by 2 frame pairs (i, j), i and j non-decreasing, first (0, 0), last (#A-1, #B-1)
//   tau     #A warp curve: frame of B matched to each frame of A (the mean of its pairs' j)
//   cost    the least sum of distances along the path
// Throws marionette::invalid_input otherwise.
void dtw_align(const Eigen::Ref<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>& A,
               const Eigen::Ref<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>& B,
               Eigen::Matrix<int, Eigen::Dynamic, 2, Eigen::RowMajor>& path, Eigen::VectorXd& tau, double& cost);

}  // namespace marionette
