#pragma once
// Split skinning matrices into the unit dual quaternions that DQS blends and the
// stretch (scale/shear) that it blends linearly (Kavan et al. 2008, sec. 4.2;
// Maya's dqsSupportNonRigid).
//
// Each affine M = [A | t] is written as M v = R (S v) + t: the polar
// decomposition A = R S with R a rotation and S = R^T A symmetric (from the SVD
// A = U diag(s) V^T: R = U V^T, S = V diag(s) V^T; when det A < 0 the smallest
// singular value takes the sign so that R stays a rotation). The rigid part
// [R | t] becomes the unit dual quaternion q0 + eps qe with q0 the quaternion of
// R (w >= 0) and qe = 1/2 (0, t) q0. The stretch is about the origin of the
// space M acts in (the rest space). A bone is rigid when det A > 0 and every
// singular value is within 1e-5 of one: then R = U V^T and S is exactly the
// identity, so rigid poses give standard DQS exactly.
#include <Eigen/Core>

#include "marionette/deform/skin_influences.h"

namespace marionette {

// #B unit dual quaternions, one per row: (w, x, y, z) real part then (w, x, y, z) dual part.
using DualQuatRows = Eigen::Matrix<double, Eigen::Dynamic, 8, Eigen::RowMajor>;
// #B 3x3 stretch matrices S, one row-major 3x3 per row.
using StretchRows = Eigen::Matrix<double, Eigen::Dynamic, 9, Eigen::RowMajor>;

// Inputs:
//   M  #B by 16 skinning matrices (row-major 4x4 per row), affine
// Outputs:
//   Q  #B by 8 unit dual quaternions of the rigid parts
//   S  #B by 9 stretch matrices (the identity exactly for rigid bones)
// Singular A (a bone scaled to zero) is allowed: S is then singular.
// Throws marionette::invalid_input on mismatched row counts or a non-finite or
// non-affine M (bottom row (0, 0, 0, 1) to 1e-6).
void skin_dual_quaternions(const Eigen::Ref<const SkinTransforms>& M, Eigen::Ref<DualQuatRows> Q,
                           Eigen::Ref<StretchRows> S);

}  // namespace marionette
