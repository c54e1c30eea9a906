#include "marionette/cage/cage_deform.h"

#include <string>

#include "marionette/error.h"
#include "marionette/parallel.h"
#include "../first_nonfinite.h"

namespace marionette::cage {

namespace {

void check(const CageSurface& surface, const CageBinding& binding, const std::vector<SurfaceFamily::PatchRef>& refs,
           Eigen::Index rows) {
  const Eigen::Index n = binding.faces.size();
  require(binding.uv.rows() == n && binding.offsets.rows() == n, "cage deform: inconsistent binding");
  require(rows == n, "cage deform: output has " + std::to_string(rows) + " rows, binding has " + std::to_string(n) +
                         " vertices");
  require(refs.empty() || Eigen::Index(refs.size()) == n, "cage deform: patch references of another binding");
  const int nf = surface.family().num_faces();
  for (Eigen::Index i = 0; i < n; ++i)
    require(binding.faces[i] >= 0 && binding.faces[i] < nf, "cage deform: binding is for another cage");
}

// fn(i, p') for every bound vertex, p' its deformed position.
template <typename Fn>
void for_each_point(const CageSurface& surface, const CageBinding& binding,
                    const std::vector<SurfaceFamily::PatchRef>& refs, Fn&& fn) {
  const Eigen::Index n = binding.faces.size();
  const SurfaceFamily& family = surface.family();
  const Rows3<double>& q = surface.patch_points();
  parallel_for(n, kDeformParallelMin, [&](Eigen::Index i) {
    const int f = binding.faces[i];
    const double u = binding.uv(i, 0), v = binding.uv(i, 1);
    PatchBasis b;
    if (refs.empty())
      family.basis(f, u, v, b);
    else
      family.basis_at(refs[size_t(i)], f, u, v, b);
    Eigen::Vector3d P = Eigen::Vector3d::Zero(), Du = P, Dv = P;
    for (int k = 0; k < b.count; ++k) {
      const Eigen::Vector3d c = q.row(b.index[k]).transpose();
      P += b.wP[k] * c;
      Du += b.wDu[k] * c;
      Dv += b.wDv[k] * c;
    }
    fn(i, (P + offset_frame(Du, Dv) * binding.offsets.row(i).transpose()).eval());
  });
}

}  // namespace

void cage_prepare(const SurfaceFamily& family, const CageBinding& binding,
                  std::vector<SurfaceFamily::PatchRef>& refs) {
  const Eigen::Index n = binding.faces.size();
  require(binding.uv.rows() == n, "cage prepare: inconsistent binding");
  for (Eigen::Index i = 0; i < n; ++i)
    require(binding.faces[i] >= 0 && binding.faces[i] < family.num_faces(), "cage prepare: binding is for another cage");
  refs.resize(size_t(n));
  parallel_for(n, kDeformParallelMin, [&](Eigen::Index i) {
    refs[size_t(i)] = family.locate(binding.faces[i], binding.uv(i, 0), binding.uv(i, 1));
  });
}

void cage_deform(const CageSurface& surface, const CageBinding& binding,
                 const std::vector<SurfaceFamily::PatchRef>& refs, Eigen::Ref<Rows3<float>> out) {
  check(surface, binding, refs, out.rows());
  for_each_point(surface, binding, refs,
                 [&](Eigen::Index i, const Eigen::Vector3d& p) { out.row(i) = p.transpose().cast<float>(); });
}

void cage_displace(const CageSurface& surface, const CageBinding& binding,
                   const std::vector<SurfaceFamily::PatchRef>& refs, const Eigen::Ref<const Rows3<float>>& base,
                   const Eigen::Ref<const Rows3<float>>& reference, const float* weights, Eigen::Ref<Rows3<float>> out) {
  check(surface, binding, refs, out.rows());
  require(base.rows() == out.rows() && reference.rows() == out.rows(), "cage displace: base, reference and output differ in size");
  detail::require_finite_rows(base, "cage displace", "base");
  detail::require_finite_rows(reference, "cage displace", "reference");
  for_each_point(surface, binding, refs, [&](Eigen::Index i, const Eigen::Vector3d& p) {
    // Difference in float, as (float(p') - reference) would be: an unmoved cage adds exactly 0.
    const Eigen::RowVector3f d = p.transpose().cast<float>() - reference.row(i);
    out.row(i) = base.row(i) + (weights ? weights[i] : 1.0f) * d;
  });
}

}  // namespace marionette::cage
