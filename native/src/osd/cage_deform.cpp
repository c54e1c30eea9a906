#include "marionette/osd/cage_deform.h"

#include <string>

#include "marionette/error.h"

namespace marionette::osd {

void cage_deform(const CageSurface& surface, const CageBinding& binding, Eigen::Ref<FloatPoints> out) {
  const Eigen::Index n = binding.faces.size();
  require(binding.uv.rows() == n && binding.offsets.rows() == n, "cage deform: inconsistent binding");
  require(out.rows() == n, "cage deform: output has " + std::to_string(out.rows()) + " rows, binding has " +
                               std::to_string(n) + " vertices");
  const int nf = surface.family().num_faces();
  for (Eigen::Index i = 0; i < n; ++i)
    require(binding.faces[i] >= 0 && binding.faces[i] < nf, "cage deform: binding is for another cage");
#pragma omp parallel for schedule(static) if (n > 2048)
  for (Eigen::Index i = 0; i < n; ++i) {
    Eigen::Vector3d P, Du, Dv;
    surface.evaluate(binding.faces[i], binding.uv(i, 0), binding.uv(i, 1), P, Du, Dv);
    out.row(i) = (P + offset_frame(Du, Dv) * binding.offsets.row(i).transpose()).transpose().cast<float>();
  }
}

}  // namespace marionette::osd
