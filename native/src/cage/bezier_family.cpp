#include "marionette/cage/bezier_family.h"

#include <algorithm>

#include "marionette/error.h"
#include "marionette/math/bernstein.h"

namespace marionette::cage {

BezierFamily::BezierFamily(int num_patches) : num_patches_(num_patches) {
  require(num_patches >= 1, "bezier cage: needs at least one patch");
  identity_.resize(16 * num_patches, 16 * num_patches);
  identity_.setIdentity();
}

void BezierFamily::basis(int face, double u, double v, PatchBasis& b, bool second) const {
  require(face >= 0 && face < num_patches_, "bezier cage: patch index out of range");
  u = std::clamp(u, 0.0, 1.0);
  v = std::clamp(v, 0.0, 1.0);
  // Cubic Bernstein values, and derivatives from the quadratic ones:
  // d/du B_i^3 = 3 (B_{i-1}^2 - B_i^2), d2/du2 B_i^3 = 6 (B_{i-2}^1 - 2 B_{i-1}^1 + B_i^1).
  double bu[4], bv[4], qu[3], qv[3], du[4], dv[4], duu[4], dvv[4];
  const double lu[2] = {1 - u, u}, lv[2] = {1 - v, v};
  auto lin = [](const double* l, int k) { return k >= 0 && k <= 1 ? l[k] : 0.0; };
  bernstein_basis(3, u, bu);
  bernstein_basis(3, v, bv);
  bernstein_basis(2, u, qu);
  bernstein_basis(2, v, qv);
  for (int i = 0; i < 4; ++i) {
    du[i] = 3.0 * ((i > 0 ? qu[i - 1] : 0.0) - (i < 3 ? qu[i] : 0.0));
    dv[i] = 3.0 * ((i > 0 ? qv[i - 1] : 0.0) - (i < 3 ? qv[i] : 0.0));
    duu[i] = 6.0 * (lin(lu, i - 2) - 2 * lin(lu, i - 1) + lin(lu, i));
    dvv[i] = 6.0 * (lin(lv, i - 2) - 2 * lin(lv, i - 1) + lin(lv, i));
  }
  b.count = 16;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) {
      const int k = 4 * i + j;
      b.index[k] = 16 * face + k;
      b.wP[k] = bu[i] * bv[j];
      b.wDu[k] = du[i] * bv[j];
      b.wDv[k] = bu[i] * dv[j];
      if (second) {
        b.wDuu[k] = duu[i] * bv[j];
        b.wDuv[k] = du[i] * dv[j];
        b.wDvv[k] = bu[i] * dvv[j];
      }
    }
}

}  // namespace marionette::cage
