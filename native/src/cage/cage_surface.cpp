#include "marionette/cage/cage_surface.h"

#include <Eigen/Geometry>

#include <cmath>
#include <string>

#include "marionette/error.h"
#include "marionette/parallel.h"

namespace marionette::cage {

Eigen::Matrix3d offset_frame(const Eigen::Vector3d& Du, const Eigen::Vector3d& Dv) {
  const Eigen::Vector3d c = Du.cross(Dv);
  const double area = c.norm();
  Eigen::Matrix3d J;
  J.col(0) = Du;
  J.col(1) = Dv;
  // Below rounding level of the tangents the cross product's direction is noise.
  const bool flat = !(area > 1e-14 * Du.norm() * Dv.norm()) || area == 0;
  J.col(2) = flat ? Eigen::Vector3d::Zero() : Eigen::Vector3d(c / std::sqrt(area));
  return J;
}

CageSurface::CageSurface(std::shared_ptr<const SurfaceFamily> family, const Eigen::Ref<const Rows3<double>>& controls)
    : family_(std::move(family)) {
  require(family_ != nullptr, "cage surface: no surface family");
  set_controls(controls);
}

void CageSurface::set_controls(const Eigen::Ref<const Rows3<double>>& controls) {
  require(controls.rows() == family_->num_controls(),
          "cage: expected " + std::to_string(family_->num_controls()) + " control points, got " +
              std::to_string(controls.rows()));
  require(controls.allFinite(), "cage: control points contain NaN or infinite values");
  // A plain serial row loop: the product is small (a cage's patch points), and
  // waking threads for it cost more than it saved inside Blender.
  const SparseRows& S = family_->patch_points();
  patch_points_.resize(S.rows(), 3);
  for (Eigen::Index r = 0; r < S.rows(); ++r) {
    Eigen::RowVector3d sum = Eigen::RowVector3d::Zero();
    for (SparseRows::InnerIterator it(S, r); it; ++it) sum += it.value() * controls.row(it.col());
    patch_points_.row(r) = sum;
  }
}

void CageSurface::evaluate(int face, double u, double v, Eigen::Vector3d& P, Eigen::Vector3d& Du,
                           Eigen::Vector3d& Dv) const {
  PatchBasis b;
  family_->basis(face, u, v, b);
  P.setZero();
  Du.setZero();
  Dv.setZero();
  for (int i = 0; i < b.count; ++i) {
    const Eigen::Vector3d q = patch_points_.row(b.index[i]).transpose();
    P += b.wP[i] * q;
    Du += b.wDu[i] * q;
    Dv += b.wDv[i] * q;
  }
}

void CageSurface::evaluate(int face, double u, double v, Eigen::Vector3d& P, Eigen::Vector3d& Du,
                           Eigen::Vector3d& Dv, Eigen::Vector3d& Duu, Eigen::Vector3d& Duv,
                           Eigen::Vector3d& Dvv) const {
  PatchBasis b;
  family_->basis(face, u, v, b, true);
  P = Du = Dv = Duu = Duv = Dvv = Eigen::Vector3d::Zero();
  for (int i = 0; i < b.count; ++i) {
    const Eigen::Vector3d q = patch_points_.row(b.index[i]).transpose();
    P += b.wP[i] * q;
    Du += b.wDu[i] * q;
    Dv += b.wDv[i] * q;
    Duu += b.wDuu[i] * q;
    Duv += b.wDuv[i] * q;
    Dvv += b.wDvv[i] * q;
  }
}

void CageSurface::evaluate(const Eigen::Ref<const Eigen::VectorXi>& faces, const Eigen::Ref<const Params>& UV,
                           Rows3<double>& P, Rows3<double>& Du, Rows3<double>& Dv) const {
  require(faces.size() == UV.rows(), "cage evaluate: faces and uv differ in length");
  require(UV.allFinite(), "cage evaluate: uv contains NaN or infinite values");
  const int nf = family_->num_faces();
  for (Eigen::Index i = 0; i < faces.size(); ++i)
    require(faces[i] >= 0 && faces[i] < nf, "cage evaluate: face index out of range");
  const Eigen::Index n = faces.size();
  P.resize(n, 3);
  Du.resize(n, 3);
  Dv.resize(n, 3);
  parallel_for(n, 32768, [&](Eigen::Index i) {
    Eigen::Vector3d p, du, dv;
    evaluate(faces[i], UV(i, 0), UV(i, 1), p, du, dv);
    P.row(i) = p;
    Du.row(i) = du;
    Dv.row(i) = dv;
  });
}

}  // namespace marionette::cage
