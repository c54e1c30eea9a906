#pragma once
// The vertex -> bone influence table of a skin, built (and checked) once at
// bind time, then read every frame by lbs, dqs and skin_blend.
//
// Layout: compressed rows (CSR), so a vertex may have any number of influences.
// Vertex v is influenced by bones()[offsets()[v] .. offsets()[v+1]) with the
// matching weights(). A fixed k per vertex (Blender's usual "limit total" of 4)
// is the special case offsets = (0, k, 2k, ...); the kernels run the same loop
// either way: a kernel specialised for a dense #V by 4 layout (k fixed at compile
// time, offsets not read) measured no faster at 1M vertices x 4 influences.
#include <Eigen/Core>

#include "marionette/rows.h"

namespace marionette {

// #B affine 4x4 matrices (pose, inverse bind or skinning matrices), each row
// one row-major 4x4: a C-contiguous numpy (B, 4, 4) float64 array.
using SkinTransforms = Eigen::Matrix<double, Eigen::Dynamic, 16, Eigen::RowMajor>;

// A checked influence table: made only by skin_influences(), so every kernel
// can trust it without re-reading it. Guarantees: offsets() has #V+1 entries,
// starts at 0, never decreases and ends at #I; every bone index is in
// [0, bone_count()); every weight is finite and > 0; each vertex's influences
// are sorted by decreasing weight (ties keep their input order), so the first
// one is the vertex's largest (the DQS sign pivot). A vertex with no influence
// stays at rest.
class SkinInfluences {
 public:
  SkinInfluences() : offsets_(Eigen::VectorXi::Zero(1)) {}
  const Eigen::VectorXi& offsets() const { return offsets_; }  // #V+1
  const Eigen::VectorXi& bones() const { return bones_; }      // #I
  const Eigen::VectorXf& weights() const { return weights_; }  // #I
  int bone_count() const { return bone_count_; }               // #B
  int max_influences() const { return max_influences_; }       // most influences of one vertex
  bool normalized() const { return normalized_; }              // built with normalize = true
  Eigen::Index vertex_count() const { return offsets_.size() - 1; }
  Eigen::Index influence_count() const { return bones_.size(); }

 private:
  friend SkinInfluences skin_influences(const Eigen::Ref<const Eigen::VectorXi>&,
                                        const Eigen::Ref<const Eigen::VectorXi>&,
                                        const Eigen::Ref<const Eigen::VectorXf>&, int, bool);
  Eigen::VectorXi offsets_, bones_;
  Eigen::VectorXf weights_;
  int bone_count_ = 0, max_influences_ = 0;
  bool normalized_ = true;
};

// Build the table from raw CSR arrays (e.g. Blender's vertex groups, one group
// per bone). Zero weights are dropped. With `normalize`, each vertex's weights
// are divided by their sum (computed in float64) so that they sum to one, as
// Blender's Armature modifier does; a vertex whose weights are all zero (or that
// has none) gets no influence and stays at rest. Without it the weights are kept
// as given (LBS then scales by their sum; DQS normalises regardless).
// Inputs:
//   offsets     #V+1 row starts: offsets[0] = 0, non-decreasing, offsets[#V] = #I
//   bones       #I bone indices, each in [0, bone_count) (repeats are allowed and add up)
//   weights     #I weights, finite and >= 0
//   bone_count  #B >= 0, the number of skinning matrices the kernels will be given
//   normalize   make each vertex's weights sum to one
// Throws marionette::invalid_input on any violation of the above.
SkinInfluences skin_influences(const Eigen::Ref<const Eigen::VectorXi>& offsets,
                               const Eigen::Ref<const Eigen::VectorXi>& bones,
                               const Eigen::Ref<const Eigen::VectorXf>& weights, int bone_count,
                               bool normalize = true);

}  // namespace marionette
