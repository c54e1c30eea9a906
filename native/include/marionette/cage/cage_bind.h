#pragma once
// Binding a mesh to a cage surface: each vertex p is attached to its closest
// point S(f, u, v) on the surface and keeps its offset p - S in the
// offset_frame() coordinates (a, b, c): p = S + a Du + b Dv + c N. Away from
// boundaries and creases the closest-point offset is normal (a = b = 0).
//
// Search (CageLocator): every face is sampled on a (grid + 1)^2 lattice; each
// face's samples, padded by how far the surface can stray between them, give a
// box, and a bounding-volume hierarchy over the boxes is searched best first:
// a face is tried only while its box (then its nearest sample, less the padding)
// is nearer than the best point found so far. A tried face runs Newton on
// |S(u, v) - p|^2 from its nearest sample, (u, v) clamped to the face (no hop to
// the neighbour: the neighbour is tried too when the point lies near the edge).
// Vertices are taken in runs of 256, each search warm-started from the previous
// vertex's closest point: on a spatially coherent mesh it starts with a tight
// bound and most faces are pruned untried (the result is the same).
#include <vector>

#include "marionette/cage/cage_surface.h"

namespace marionette::cage {

struct CageBinding {
  Eigen::VectorXi faces;  // #V face per vertex
  Params uv;              // #V by 2 face parameters
  Rows3<double> offsets;         // #V by 3 offsets (a, b, c) in offset_frame() coordinates
  Eigen::VectorXd distances;  // #V distances to the closest points (filled by binding; not needed to deform)
};

struct CageBindOptions {
  int grid = 12;        // samples per face side (>= 1); 10-16 measured fastest
  int iterations = 16;  // Newton steps per tried face (>= 1)
};

// The search structure over one surface pose; bind() may be called many times
// (e.g. on chunks of a large mesh) and from several threads.
class CageLocator {
 public:
  //   surface  the cage surface at its rest pose (copied)
  CageLocator(const CageSurface& surface, const CageBindOptions& options = {});
  //   vertices  #V by 3 mesh rest positions (finite)
  // Returns the binding; parallel over vertices.
  CageBinding bind(const Eigen::Ref<const Rows3<double>>& vertices) const;

 private:
  struct Node {
    Eigen::Vector3d lo, hi;
    int first, count, left, right;  // faces order_[first, first + count); children, -1 at leaves
  };
  double closest(const Eigen::Vector3d& p, int& face, double& u, double& v) const;
  int build(int first, int count);

  CageSurface surface_;
  CageBindOptions options_;
  int samples_per_face_ = 0;
  Rows3<double> samples_;                    // #F (grid+1)^2 by 3, face-major
  std::vector<double> pad_;           // #F: how far the face strays from its samples
  std::vector<Eigen::Vector3d> lo_, hi_;  // #F padded face boxes
  std::vector<int> order_;            // faces in hierarchy order
  std::vector<Node> nodes_;
};

// One-shot: CageLocator(surface, options).bind(vertices).
CageBinding cage_bind(const CageSurface& surface, const Eigen::Ref<const Rows3<double>>& vertices,
                      const CageBindOptions& options = {});

}  // namespace marionette::cage
