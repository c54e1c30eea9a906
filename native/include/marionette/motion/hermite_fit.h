#pragma once
// Least-squares fit of C1 piecewise cubic Hermite curves to dense samples of many
// channels at once, with the SAME knots for every channel (a reduced pose keeps
// its keys at shared frames: Salient Poses, Roberts et al. 2019). The course
// notes' cubic fit (min |A x - b|^2, A^T (A x - b) = 0) with the Hermite basis:
// on segment i, u = (t - k_i) / h_i, h_i = k_{i+1} - k_i,
//   y(t) = H00(u) p_i + H10(u) h_i m_i + H01(u) p_{i+1} + H11(u) h_i m_{i+1},
// unknowns a value p and a slope m (per unit of t) at each knot. The design
// matrix is shared by all channels: its normal equations (banded, bandwidth 5)
// are factored once (Eigen's SimplicialLDLT) and the channels solved in parallel.
//
// `smoothing` (lambda >= 0) adds, at each interior knot j, the squared jump of
// the second derivative, lambda * ((y''(k_j+) - y''(k_j-)) w_j^2)^2, with w_j
// the shorter of the knot's two segments (the term is in value units like the
// residuals, and its rows stay of order one beside a short segment, so the
// normal equations keep their conditioning); and at the second and the
// last-but-one knots the jump of the third derivative (times w_j^3), the
// not-a-knot end condition. A single cubic has no jump of either, so it is still
// reproduced exactly; the terms fix slopes that no sample constrains (knots on
// consecutive samples). A ridge of 1e-12 of the largest normal-matrix diagonal
// keeps a knot without samples determined; with smoothing = 0 the result is the
// plain least-squares solution to about 1e-12 relative.
#include <Eigen/Core>

namespace marionette {

// Inputs:
//   t          #S sample times, finite, each within [knots(0), knots(#K-1)]
//   Y          #S by #C samples (row-major), finite
//   knots      #K >= 2 strictly increasing finite knot times
//   smoothing  lambda above, finite, >= 0
// Outputs:
//   values     #K by #C curve values at the knots
//   slopes     #K by #C curve slopes (dy/dt) at the knots
// Throws marionette::invalid_input otherwise.
void hermite_fit(const Eigen::Ref<const Eigen::VectorXd>& t,
                 const Eigen::Ref<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>& Y,
                 const Eigen::Ref<const Eigen::VectorXd>& knots, double smoothing,
                 Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>& values,
                 Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>& slopes);

}  // namespace marionette
