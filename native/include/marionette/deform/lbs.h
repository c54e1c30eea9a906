#pragma once
// Linear blend skinning (the course notes' "smooth skinning"):
//
//   u = (sum_i w_i M_i) v,   M_i = H_i B_i^-1 (skin_matrices)
//
// over the influences i of each vertex (skin_influences). Vertices with no
// influence are copied unchanged. With a normalised table the sum is divided by
// sum_i w_i, evaluated in T: the stored float32 weights sum to one only to ~1e-7,
// and this keeps the reproduction of affine maps at the rounding of T.
//
// Normals: with A = sum_i w_i A_i the blended linear 3x3 part, the normal goes
// by the cofactor matrix cof(A) = det(A) A^-T and is renormalised:
// n' = cof(A) n / |cof(A) n|. That is the exact normal of the blended map
// (ignoring the variation of the weights), so scale and shear are handled, and
// for a rotation (single bone, or all bones alike) it is R n, what the course
// notes' "transform as directions (x, y, z, 0), then renormalise" gives. Where
// cof(A) n vanishes (a collapsed blend) the input normal is returned.
//
// float32 positions run in float32 (per-bone data rounded to float once per
// call), float64 in float64. Multithreaded (marionette/parallel.h). U may be V itself and NU
// may be N itself (in place); no other overlap between the arrays is allowed.
#include <Eigen/Core>

#include "marionette/deform/skin_influences.h"

namespace marionette {

// Inputs:
//   V   #V by 3 rest positions (the space the skinning matrices act in)
//   N   #V by 3 rest normals (any nonzero length), or 0 by 3 for none
//   M   #B by 16 skinning matrices (row-major 4x4 per row), affine
//   W   influences of #V vertices on #B bones
// Outputs:
//   U   #V by 3 deformed positions
//   NU  #V by 3 unit deformed normals (as many rows as N)
// Throws marionette::invalid_input on mismatched sizes, NaN or infinite values
// in V, N or M, a non-affine M or overlapping outputs.
template <typename T>
void lbs(const Eigen::Ref<const Rows3<T>>& V, const Eigen::Ref<const Rows3<T>>& N,
         const Eigen::Ref<const SkinTransforms>& M, const SkinInfluences& W, Eigen::Ref<Rows3<T>> U,
         Eigen::Ref<Rows3<T>> NU);

// Positions only.
template <typename T>
void lbs(const Eigen::Ref<const Rows3<T>>& V, const Eigen::Ref<const SkinTransforms>& M,
         const SkinInfluences& W, Eigen::Ref<Rows3<T>> U) {
  Rows3<T> none(0, 3);
  lbs<T>(V, none, M, W, U, none);
}

}  // namespace marionette
