#pragma once
// Deforming a bound mesh: re-evaluate the surface at each vertex's stored
// (face, u, v) for the current control points and add back the stored offset in
// the new frame:  p' = S'(f, u, v) + [Du' Dv' N'] offset (offset_frame()).
//
// Per frame the cost is one sparse product (control points -> patch points, in
// CageSurface::set_controls) and one short basis sum per vertex; the binding
// keeps only (face, u, v, offset) per vertex (28 bytes), plus, once prepared,
// the patch each point lies in (12 bytes) so no frame searches the patch map
// again, rather than a full limit stencil (~60 weights): million-vertex meshes
// stay small. Parallel over vertices (marionette/parallel.h).
#include <vector>

#include "marionette/cage/cage_bind.h"
#include "marionette/rows.h"

namespace marionette::cage {

// Cache every vertex's patch lookup for `family` in `refs` (#V).
// Throws invalid_input for a face outside the family.
void cage_prepare(const SurfaceFamily& family, const CageBinding& binding,
                  std::vector<SurfaceFamily::PatchRef>& refs);

//   surface  the cage surface with the current (deformed) control points
//   binding  from cage_bind on the same family
//   refs     cage_prepare(surface.family(), binding), or empty (looked up per call)
//   out      #V by 3 deformed positions (#V = binding size; float32)
// Throws invalid_input on a size mismatch or a face outside the family.
void cage_deform(const CageSurface& surface, const CageBinding& binding,
                 const std::vector<SurfaceFamily::PatchRef>& refs, Eigen::Ref<Rows3<float>> out);

// The displacement of the bound points added to other positions, in one pass:
//   out = base + w (p' - reference)
//   base, reference  #V by 3 (reference: usually cage_deform at the rest cage)
//   weights          #V per-vertex factors, or nullptr for all ones
void cage_displace(const CageSurface& surface, const CageBinding& binding,
                   const std::vector<SurfaceFamily::PatchRef>& refs, const Eigen::Ref<const Rows3<float>>& base,
                   const Eigen::Ref<const Rows3<float>>& reference, const float* weights, Eigen::Ref<Rows3<float>> out);

}  // namespace marionette::cage
