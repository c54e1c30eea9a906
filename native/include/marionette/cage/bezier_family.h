#pragma once
// A cage of bicubic Bezier patches, evaluated directly in the Bernstein basis:
//
//   S_f(u, v) = sum_{i,j=0..3} b_f,ij B_i^3(u) B_j^3(v)
//
// The control points are the patches' 4 x 4 grids one after another: control
// row 16 f + 4 i + j holds b_f,ij (i along u, as math/bezier_patch.h), so
// #C = 16 #patches and the patch points are the control points (identity map).
// Patches do not share points: continuity across patches is the caller's.
#include "marionette/cage/cage_surface.h"

namespace marionette::cage {

class BezierFamily : public SurfaceFamily {
 public:
  // num_patches >= 1; throws invalid_input otherwise.
  explicit BezierFamily(int num_patches);

  int num_faces() const override { return num_patches_; }
  int num_controls() const override { return 16 * num_patches_; }
  const SparseRows& patch_points() const override { return identity_; }
  void basis(int face, double u, double v, PatchBasis& b, bool second = false) const override;

 private:
  int num_patches_;
  SparseRows identity_;
};

}  // namespace marionette::cage
