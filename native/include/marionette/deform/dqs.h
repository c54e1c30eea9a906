#pragma once
// Dual quaternion skinning (Kavan, Collins, Zara, O'Sullivan 2008), with
// Maya-style support for non-rigid bones (dqsSupportNonRigid).
//
// Per bone, skin_dual_quaternions splits M_i v = R_i (S_i v) + t_i into a unit
// dual quaternion q_i (rigid [R_i | t_i]) and a stretch S_i. Per vertex, with
// its influences sorted by decreasing weight (skin_influences), so that p = q_0
// is the real part of its largest-weight bone:
//
//   s_i = sign(<real(q_i), real(p)>)          (antipodality: q and -q are one motion)
//   b   = sum_i s_i w_i q_i,   c = b / |real(b)|
//   S   = I + sum_i w_i (S_i - I) / sum_i w_i (the weighted mean of the S_i; only
//                                              non-rigid bones contribute to the sum)
//   u   = c applied to (S v):  r0 = real(c) = (a0, d0), re = dual(c) = (ae, de),
//         x = S v,  u = x + 2 d0 x (d0 x x + a0 x) + 2 (a0 de - ae d0 + d0 x de)
//
// So the stretch is blended linearly and applied first, in rest space, then the
// blended rigid motion. With rigid bones S = I exactly and this is standard DQS;
// a single influence reproduces M_i exactly; all bones alike reproduce their
// common map. Normals: n' = R(c) cof(S) n, renormalised (cof as in lbs.h; for
// rigid bones simply the rotated normal); where that vanishes the input normal
// is returned. Precision, threading and in-place rules as for lbs.
#include <Eigen/Core>

#include "marionette/deform/skin_dual_quaternions.h"
#include "marionette/deform/skin_influences.h"

namespace marionette {

// From skinning matrices. Inputs:
//   V   #V by 3 rest positions
//   N   #V by 3 rest normals, or 0 by 3 for none
//   M   #B by 16 skinning matrices (row-major 4x4 per row), affine
//   W   influences of #V vertices on #B bones
// Outputs:
//   U   #V by 3 deformed positions
//   NU  #V by 3 unit deformed normals (as many rows as N)
// Throws marionette::invalid_input as lbs does.
template <typename T>
void dqs(const Eigen::Ref<const Rows3<T>>& V, const Eigen::Ref<const Rows3<T>>& N,
         const Eigen::Ref<const SkinTransforms>& M, const SkinInfluences& W, Eigen::Ref<Rows3<T>> U,
         Eigen::Ref<Rows3<T>> NU);

// From dual quaternions directly. Inputs as above but:
//   Q   #B by 8 unit dual quaternions (real (w, x, y, z), dual (w, x, y, z)); the
//       sign of each is irrelevant. |real| = 1 and <real, dual> = 0 to 1e-5.
//   S   #B by 9 stretch matrices (row-major 3x3), or 0 by 9 for all rigid
// Throws marionette::invalid_input on mismatched sizes, non-finite values or a
// dual quaternion that is not unit.
template <typename T>
void dqs(const Eigen::Ref<const Rows3<T>>& V, const Eigen::Ref<const Rows3<T>>& N,
         const Eigen::Ref<const DualQuatRows>& Q, const Eigen::Ref<const StretchRows>& S,
         const SkinInfluences& W, Eigen::Ref<Rows3<T>> U, Eigen::Ref<Rows3<T>> NU);

// Positions only, from skinning matrices.
template <typename T>
void dqs(const Eigen::Ref<const Rows3<T>>& V, const Eigen::Ref<const SkinTransforms>& M,
         const SkinInfluences& W, Eigen::Ref<Rows3<T>> U) {
  Rows3<T> none(0, 3);
  dqs<T>(V, none, M, W, U, none);
}

}  // namespace marionette
