#pragma once
// A quad mesh sampling a cage surface: every face is sampled on an (n+1) x (n+1)
// grid at u = i / n, v = j / n and split into n x n quads. Vertices are per face
// (not welded across face edges: the surface is continuous there, so welding by
// position is left to the caller); each keeps its face and its (u, v) in that
// face's [0, 1]^2, which double as per-face UVs (no atlas).
#include "marionette/cage/cage_surface.h"

namespace marionette::cage {

//   surface  the cage surface
//   n        subdivisions per face side (>= 1)
//   V        #F (n+1)^2 by 3 positions; vertex (f, i, j) is row (f (n+1) + i) (n+1) + j
//   Q        #F n^2 by 4 quads (vertex rows), counter-clockwise about Du x Dv
//   UV       same rows as V: (u, v) in the vertex's face
//   faces    same rows as V: the face of each vertex
void cage_polygonise(const CageSurface& surface, int n, Rows3<double>& V, Eigen::Matrix<int, Eigen::Dynamic, 4, Eigen::RowMajor>& Q,
                     Params& UV, Eigen::VectorXi& faces);

}  // namespace marionette::cage
