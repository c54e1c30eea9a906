#pragma once
// Free-form deformation by a trivariate Bezier lattice (Sederberg & Parry 1986),
// positional like Blender's Lattice modifier: each vertex is deformed by where it
// sits inside the lattice's rest box, not by any precomputed binding.
//
// For a vertex v (mesh object space), with q = M v (lattice-local) and the
// normalised box coordinates x = (q - grid_min) / (grid_max - grid_min):
//
//   out = v + w(q) * A^-1 * D(c),   D(c) = sum_ijk (P_ijk - G_ijk) B_i^l(c0) B_j^m(c1) B_k^n(c2)
//
// where A is the linear 3x3 part of M, (l, m, n) = points - 1 are the degrees,
// G_ijk = grid_min + (i/l, j/m, k/n) * (grid_max - grid_min) is the regular rest
// grid, and D is the deformed-minus-rest displacement field. Because Bernstein
// polynomials reproduce linear functions, this equals M^-1 sum_ijk P_ijk B(x)
// inside the box: the classic FFD mapped back to mesh space. An unmoved lattice
// (P == G) is the identity exactly. The rest control points are thus implied by
// grid_min/grid_max (Blender's `point.co` is such a regular grid).
//
// Vertices are inside when x is in [0, 1]^3, up to the rounding error of x
// (8 epsilons of the input type times the magnitude of the terms summed to get
// x), so vertices placed on a face of the box count as inside. Let dist be the Euclidean
// distance, in lattice-local units, from q to the box [grid_min, grid_max]
// (0 inside), and f = 1 when falloff == 0, else with t = min(dist / falloff, 1)
// the smoothstep falloff f = (1 - t)^2 (1 + 2t) (1 at the box, 0 from falloff
// on, zero slope at both ends). Then, by `outside`:
//   unaffected    c = x, w = 1 inside and 0 outside (falloff is ignored); the
//                 result jumps at the box faces unless the boundary points are unmoved.
//   clamped       c = clamp(x, 0, 1) (the closest point of the box), w = f. The
//                 displacement is continuous across the faces. Blender's lattice
//                 clamps like this (no falloff): a 2x2x2 KEY_LINEAR lattice gives
//                 exactly this result everywhere (tests/blender/ffd_kernel).
//   extrapolated  c = x (the polynomial continued outside the box), w = f.
//                 Grows like dist^degree: use a falloff for high degrees.
//
// Float32 positions run in float32 when every degree is <= 7 (the hot path) and
// in float64 otherwise; float64 positions always run in float64. Multithreaded
// (marionette/parallel.h). `out` may be `V` itself (in-place), but must not overlap it otherwise.
#include <Eigen/Core>

#include "marionette/rows.h"

namespace marionette {

enum class FfdOutside { unaffected, clamped, extrapolated };

// Inputs:
//   V         #V by 3 rest positions, mesh object space
//   M         4 by 4 affine mesh -> lattice-local map (lattice.matrix_world^-1 @
//             mesh.matrix_world); bottom row (0,0,0,1) to 1e-6, linear part invertible
//   points    (l+1, m+1, n+1) control points per axis, each in 2..64
//   P         #P by 3 deformed control points, lattice-local, #P = (l+1)(m+1)(n+1),
//             index i + j (l+1) + k (l+1)(m+1) (u fastest, as in Blender's lattice.points)
//   grid_min  lattice-local corner of the rest grid (the position of point (0,0,0))
//   grid_max  opposite corner (point (l,m,n)), > grid_min componentwise
//   outside   what happens outside the rest box (see above)
//   falloff   >= 0 distance over which the effect fades outside (0: no fade)
// Output:
//   out       #V by 3 deformed positions, mesh object space
// Throws marionette::invalid_input on mismatched sizes, a resolution outside
// 2..64, non-finite or empty-box grid bounds, a non-affine, singular or
// non-finite M, non-finite P or V (naming V's first bad row; checked in parallel
// before anything is written), or a negative or non-finite falloff.
// The instruction-set path ffd() runs on this CPU now: "avx512", "avx2" or
// "portable" (baseline x86-64 or another architecture). The widest the CPU has,
// capped by the environment variable MARIONETTE_KERNEL_ISA = "avx2" or "portable"
// (read on every call; the tests use it to cover every path).
const char* ffd_isa();

template <typename T>
void ffd(const Eigen::Ref<const Rows3<T>>& V, const Eigen::Matrix4d& M,
         const Eigen::Array3i& points, const Eigen::Ref<const Rows3<double>>& P,
         const Eigen::Vector3d& grid_min, const Eigen::Vector3d& grid_max, FfdOutside outside,
         double falloff, Eigen::Ref<Rows3<T>> out);

}  // namespace marionette
