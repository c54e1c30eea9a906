#pragma once
// The course notes' LERP blendshape formula:
//
//   v* = v_base + sum_i w_i (v_i - v_base)
//
// from sparse deltas (sparse_deltas.h). Normals are blended the same way and
// renormalised: n* = m / |m|, m = n_base + sum_i w_i (n_i - n_base), falling back
// to n_base where m vanishes. Accumulation runs in T, in target order (as
// Blender's shape-key evaluation does), over vertex ranges of a few thousand rows
// that stay in cache; ranges are spread over threads (TBB) for large meshes.
// Targets with weight 0 cost nothing. For positions `out` may be `base` itself
// (in place); for normals it may not (base normals are the fallback).
#include <Eigen/Core>

#include "marionette/blendshape/sparse_deltas.h"

namespace marionette {

// Inputs:
//   base     #V by 3 base positions (the deltas' vertex count)
//   deltas   #K sparse targets over #V vertices
//   weights  #K weights (any real values; bounds are the caller's business)
// Output:
//   out      #V by 3 mixed positions
// Throws marionette::invalid_input on mismatched sizes or non-finite weights.
template <typename T>
void blendshape_mix(const Eigen::Ref<const Rows3<T>>& base, const SparseDeltas<T>& deltas,
                    const Eigen::Ref<const Eigen::Matrix<T, Eigen::Dynamic, 1>>& weights,
                    Eigen::Ref<Rows3<T>> out);

// Normals: as blendshape_mix on #V by 3 base normals and normal deltas, then
// every row renormalised.
template <typename T>
void blendshape_mix_normals(const Eigen::Ref<const Rows3<T>>& base_normals, const SparseDeltas<T>& normal_deltas,
                            const Eigen::Ref<const Eigen::Matrix<T, Eigen::Dynamic, 1>>& weights,
                            Eigen::Ref<Rows3<T>> out);

}  // namespace marionette
