#pragma once
// Catmull-Clark limit surface of a polygon cage, evaluated by OpenSubdiv.
//
// Pipeline of OpenSubdiv's far tutorials 5.1 / 5.3: Far::TopologyDescriptor ->
// TopologyRefiner (SCHEME_CATMARK) -> adaptive refinement -> PatchTable with
// Gregory basis end caps around extraordinary vertices -> PatchMap. The refined
// vertices of every level and the end caps' local points are combined into one
// sparse stencil matrix over the cage vertices (patch_points()), so moving the
// cage re-evaluates as one sparse product.
//
// Faces are ptex faces (Far::PtexIndices): a quad is one face, an n-gon (also a
// triangle) is n quad sub-faces, each with (u, v) in [0, 1]^2 from its corner
// at the n-gon's vertex.
#include <Eigen/Core>
#include <array>
#include <memory>
#include <vector>

#include "marionette/cage/cage_surface.h"

namespace marionette::cage::osd {

// Blender's edge or vertex crease (0..1) as an OpenSubdiv sharpness, as Blender's
// Subdivision Surface modifier converts both (BKE_subdiv_crease_to_sharpness_f,
// Blender 3.x): sharpness = 10 * crease^2, so crease 1 is infinitely sharp (10).
inline double blender_crease_sharpness(double crease) { return 10.0 * crease * crease; }

struct CatmullClarkOptions {
  // Adaptive isolation level around extraordinary vertices and creases (1..10).
  int isolation = 6;
  // true: boundary edges and corner vertices (valence-2 boundary vertices) stay
  // sharp (VTX_BOUNDARY_EDGE_AND_CORNER, Blender's boundary_smooth =
  // 'PRESERVE_CORNERS'); false: VTX_BOUNDARY_EDGE_ONLY, Blender's default 'ALL'.
  bool keep_corners = true;
};

class CatmullClarkFamily : public SurfaceFamily {
 public:
  //   num_vertices    #C cage vertices
  //   face_sizes      #F vertex counts (each >= 3)
  //   face_vertices   sum(face_sizes) vertex indices, faces one after another
  //   crease_edges    #E by 2 vertex index pairs of cage edges (may be empty)
  //   crease_sharpness #E OpenSubdiv sharpness values >= 0 (see blender_crease_sharpness)
  //   corner_vertices  #K cage vertex indices with a vertex sharpness (may be empty)
  //   corner_sharpness #K OpenSubdiv vertex sharpness values >= 0 (Blender's vertex crease)
  // Throws invalid_input for an empty cage, bad sizes or indices, repeated
  // vertices in a face, a crease pair that is not an edge, and non-manifold
  // topology (edges of more than two faces, or faces meeting at a vertex only).
  CatmullClarkFamily(int num_vertices, const std::vector<int>& face_sizes, const std::vector<int>& face_vertices,
                     const std::vector<std::array<int, 2>>& crease_edges = {},
                     const std::vector<double>& crease_sharpness = {}, const std::vector<int>& corner_vertices = {},
                     const std::vector<double>& corner_sharpness = {}, const CatmullClarkOptions& options = {});
  // The same from arrays: crease_edges #E by 2, the others vectors (as above).
  using IndexPairs = Eigen::Matrix<int, Eigen::Dynamic, 2, Eigen::RowMajor>;
  CatmullClarkFamily(int num_vertices, const Eigen::Ref<const Eigen::VectorXi>& face_sizes,
                     const Eigen::Ref<const Eigen::VectorXi>& face_vertices,
                     const Eigen::Ref<const IndexPairs>& crease_edges,
                     const Eigen::Ref<const Eigen::VectorXd>& crease_sharpness,
                     const Eigen::Ref<const Eigen::VectorXi>& corner_vertices,
                     const Eigen::Ref<const Eigen::VectorXd>& corner_sharpness, const CatmullClarkOptions& options = {});
  ~CatmullClarkFamily() override;

  int num_faces() const override;
  int num_controls() const override;
  const SparseRows& patch_points() const override;
  void basis(int face, double u, double v, PatchBasis& b, bool second = false) const override;
  PatchRef locate(int face, double u, double v) const override;
  void basis_at(const PatchRef& ref, int face, double u, double v, PatchBasis& b) const override;

  // The cage face a ptex face belongs to, and the first ptex face of a cage face.
  int base_face(int ptex_face) const;
  int first_ptex_face(int base_face) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace marionette::cage::osd
