#pragma once
// A spline cage's smooth surface: a set of parametric faces over [0, 1]^2, each
// a linear function of the cage's #C control points.
//
// Two levels, as in OpenSubdiv's far tutorials: the control points first map
// linearly to #K "patch points" (a sparse K by C matrix: for Catmull-Clark the
// refined vertices of every level plus the patches' local points, for Bezier
// patches the identity), then each face point is a short weighted sum of patch
// points (PatchBasis). A SurfaceFamily holds the topology half (built once); a
// CageSurface adds the current control points.
#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <memory>

#include "marionette/rows.h"

namespace marionette::cage {

// #N by 2 face parameters (u, v), one per row.
using Params = Eigen::Matrix<double, Eigen::Dynamic, 2, Eigen::RowMajor>;
// Sparse linear maps between point sets (rows: outputs, columns: inputs).
using SparseRows = Eigen::SparseMatrix<double, Eigen::RowMajor, int>;

// Weights of position and derivatives at one (face, u, v) over at most 20 patch
// points (a Gregory basis patch has 20, B-spline and Bezier 16). The second
// derivative weights are filled only when asked for.
struct PatchBasis {
  static constexpr int capacity = 20;
  int count = 0;
  int index[capacity];
  double wP[capacity], wDu[capacity], wDv[capacity];
  double wDuu[capacity], wDuv[capacity], wDvv[capacity];
};

// The topology half of a cage surface. Faces are ptex faces for Catmull-Clark
// (a quad is one face, an n-gon n sub-faces), patches for Bezier cages.
class SurfaceFamily {
 public:
  virtual ~SurfaceFamily() = default;
  virtual int num_faces() const = 0;
  virtual int num_controls() const = 0;
  // #K by #C: the patch points as combinations of the control points.
  virtual const SparseRows& patch_points() const = 0;
  // Basis at (face, u, v), with second derivatives when `second`; u, v are
  // clamped to [0, 1]. Thread-safe.
  virtual void basis(int face, double u, double v, PatchBasis& b, bool second = false) const = 0;

  // What basis() looks up for a point, kept so that evaluating the same points
  // again (every frame of a deformation) skips the search: for Catmull-Clark the
  // patch the PatchMap finds, for Bezier the patch itself.
  struct PatchRef {
    int array = -1, patch = -1, vertex = -1;
  };
  virtual PatchRef locate(int face, double u, double v) const { return {face, face, 0}; }
  // basis(face, u, v, b) given locate(face, u, v) (first derivatives only).
  virtual void basis_at(const PatchRef& ref, int face, double u, double v, PatchBasis& b) const {
    (void)ref;
    basis(face, u, v, b);
  }
};

// The basis offsets are stored in, at a surface point: the columns (Du, Dv, N)
// with N = (Du x Dv) / sqrt|Du x Dv|, a normal whose length is the square root
// of the area element. A tangential offset a Du + b Dv is carried by the
// surface's differential, so it is the same vector whichever ptex face (and
// parametrisation) a point is bound to; the normal part scales with the square
// root of the local area change, so similarities (rigid motion and uniform
// scale) of the cage map a bound mesh by the same similarity. Where the
// tangents are parallel or vanish N is 0 (never NaN).
Eigen::Matrix3d offset_frame(const Eigen::Vector3d& Du, const Eigen::Vector3d& Dv);

// A family plus current control points.
class CageSurface {
 public:
  // controls  #C by 3 control points (finite; #C = family->num_controls())
  CageSurface(std::shared_ptr<const SurfaceFamily> family, const Eigen::Ref<const Rows3<double>>& controls);
  // Replace the control points (same count), recomputing the patch points.
  void set_controls(const Eigen::Ref<const Rows3<double>>& controls);

  const SurfaceFamily& family() const { return *family_; }
  const std::shared_ptr<const SurfaceFamily>& family_ptr() const { return family_; }
  const Rows3<double>& patch_points() const { return patch_points_; }

  // Position and partial derivatives at one (face, u, v). Thread-safe.
  void evaluate(int face, double u, double v, Eigen::Vector3d& P, Eigen::Vector3d& Du,
                Eigen::Vector3d& Dv) const;
  // With second derivatives too (for Newton steps).
  void evaluate(int face, double u, double v, Eigen::Vector3d& P, Eigen::Vector3d& Du, Eigen::Vector3d& Dv,
                Eigen::Vector3d& Duu, Eigen::Vector3d& Duv, Eigen::Vector3d& Dvv) const;
  // The same for many: faces #N, UV #N by 2; P, Du, Dv #N by 3 (sized here).
  void evaluate(const Eigen::Ref<const Eigen::VectorXi>& faces, const Eigen::Ref<const Params>& UV, Rows3<double>& P,
                Rows3<double>& Du, Rows3<double>& Dv) const;

 private:
  std::shared_ptr<const SurfaceFamily> family_;
  Rows3<double> patch_points_;
};

}  // namespace marionette::cage
