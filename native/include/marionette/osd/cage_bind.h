#pragma once
// Binding a mesh to a cage surface: each vertex p is attached to its closest
// point S(f, u, v) on the surface and keeps its offset p - S in the surface's
// local orthonormal frame (t, b, n) of surface_frame() (unit Du, n x t, unit
// Du x Dv). Offsets in an orthonormal frame follow rotations of the surface
// exactly and keep their length under stretch (the raw (Du, Dv, N) basis would
// scale them with the parametrisation).
//
// Search: every face is sampled on a (grid + 1)^2 lattice; a uniform grid over
// the samples gives, per vertex, the `candidates` distinct faces with the nearest
// samples; Gauss-Newton on |S(u, v) - p|^2 from each, with (u, v) clamped to the
// face (no hop to the neighbour: the neighbour is itself a candidate when the
// point lies near the shared edge), and the nearest result wins.
#include "marionette/osd/cage_surface.h"

namespace marionette::osd {

struct CageBinding {
  Eigen::VectorXi faces;  // #V face per vertex
  Params uv;              // #V by 2 face parameters
  Points offsets;         // #V by 3 offsets (t, b, n coordinates)
};

struct CageBindOptions {
  int grid = 8;        // samples per face side (>= 1)
  int candidates = 4;  // faces tried per vertex (>= 1)
  int iterations = 16; // Newton steps per candidate
};

//   surface   the cage surface at its rest pose
//   vertices  #V by 3 mesh rest positions (finite)
// Returns the binding; OpenMP-parallel over vertices.
CageBinding cage_bind(const CageSurface& surface, const Eigen::Ref<const Points>& vertices,
                      const CageBindOptions& options = {});

}  // namespace marionette::osd
