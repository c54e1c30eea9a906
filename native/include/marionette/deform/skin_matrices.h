#pragma once
// Per-frame skinning matrices M_i = H_i B_i^-1: the map from a bone's rest
// (bind) frame to its posed frame, applied to rest-space vertices. Computed
// once per frame for all bones, before lbs / dqs / skin_blend.
#include "marionette/deform/skin_influences.h"

namespace marionette {

// Inputs:
//   H      #B by 16 posed bone matrices (row-major 4x4 per row), affine
//   B_inv  #B by 16 inverse bind matrices, affine
// Output:
//   M      #B by 16 skinning matrices H_i B_inv_i (may be H or B_inv itself)
// In Blender, in the mesh object's space (Mo = mesh.matrix_world, Ao =
// armature.matrix_world): H_i = Mo^-1 Ao pose_bone.matrix and
// B_inv_i = bone.matrix_local^-1 Ao^-1 Mo.
// Throws marionette::invalid_input when the row counts differ, or a matrix is
// not finite or not affine (bottom row (0, 0, 0, 1) to 1e-6).
void skin_matrices(const Eigen::Ref<const SkinTransforms>& H, const Eigen::Ref<const SkinTransforms>& B_inv,
                   Eigen::Ref<SkinTransforms> M);

}  // namespace marionette
