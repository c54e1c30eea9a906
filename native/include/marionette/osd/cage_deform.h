#pragma once
// Deforming a bound mesh: re-evaluate the surface at each vertex's stored
// (face, u, v) for the current control points and add back the stored offset in
// the new frame:  p' = S'(f, u, v) + [Du' Dv' N'] offset (offset_frame()).
//
// Per frame the cost is one sparse product (control points -> patch points, in
// CageSurface::set_controls) and one short basis sum per vertex; the binding
// keeps only (face, u, v, offset) per vertex (28 bytes) rather than a full limit
// stencil (~60 weights) so that million-vertex meshes stay small.
#include "marionette/osd/cage_bind.h"

namespace marionette::osd {

using FloatPoints = Eigen::Matrix<float, Eigen::Dynamic, 3, Eigen::RowMajor>;

//   surface  the cage surface with the current (deformed) control points
//   binding  from cage_bind on the same family
//   out      #V by 3 deformed positions (#V = binding size; float32)
// Throws invalid_input on a size mismatch or a face outside the family.
void cage_deform(const CageSurface& surface, const CageBinding& binding, Eigen::Ref<FloatPoints> out);

}  // namespace marionette::osd
