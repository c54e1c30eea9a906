#pragma once
// A per-vertex mix of linear blend and dual quaternion skinning (Blender's
// "preserve volume" amount painted per vertex, Maya's blend weights):
//
//   u = (1 - b) lbs(v) + b dqs(v),   n' = normalise((1 - b) n_lbs + b n_dqs)
//
// computed in one pass over the influences (see lbs.h and dqs.h for each term;
// where the two normals cancel, the DQS normal is returned). b = 0 gives lbs and
// b = 1 gives dqs exactly. Precision, threading and in-place rules as for lbs.
#include <Eigen/Core>

#include "marionette/deform/skin_influences.h"

namespace marionette {

// Inputs:
//   V   #V by 3 rest positions
//   N   #V by 3 rest normals, or 0 by 3 for none
//   M   #B by 16 skinning matrices (row-major 4x4 per row), affine
//   W   influences of #V vertices on #B bones
//   b   #V blend factors in [0, 1] (0: LBS, 1: DQS)
// Outputs:
//   U   #V by 3 deformed positions
//   NU  #V by 3 unit deformed normals (as many rows as N)
// Throws marionette::invalid_input as lbs does, and for b of the wrong length,
// outside [0, 1] or NaN.
template <typename T>
void skin_blend(const Eigen::Ref<const Rows3<T>>& V, const Eigen::Ref<const Rows3<T>>& N,
                const Eigen::Ref<const SkinTransforms>& M, const SkinInfluences& W,
                const Eigen::Ref<const Eigen::Matrix<T, Eigen::Dynamic, 1>>& b, Eigen::Ref<Rows3<T>> U,
                Eigen::Ref<Rows3<T>> NU);

// Positions only.
template <typename T>
void skin_blend(const Eigen::Ref<const Rows3<T>>& V, const Eigen::Ref<const SkinTransforms>& M,
                const SkinInfluences& W, const Eigen::Ref<const Eigen::Matrix<T, Eigen::Dynamic, 1>>& b,
                Eigen::Ref<Rows3<T>> U) {
  Rows3<T> none(0, 3);
  skin_blend<T>(V, none, M, W, b, U, none);
}

}  // namespace marionette
