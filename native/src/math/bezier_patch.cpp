#include "marionette/math/bezier_patch.h"

#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <string>

#include "marionette/error.h"
#include "marionette/math/bernstein.h"
#include "marionette/math/curve_types.h"
#include "marionette/parallel.h"

namespace marionette {
namespace {

template <typename T>
using Row3 = Eigen::Matrix<T, 1, 3>;

// B_i^n(s) and d/ds B_i^n(s) = n (B_{i-1}^{n-1}(s) - B_i^{n-1}(s)), i = 0..n.
template <typename T>
void basis_and_derivative(int n, T s, T* b, T* db) {
  bernstein_basis<T>(n, s, b);
  T lower[bezier_max_degree + 1];
  bernstein_basis<T>(n - 1, s, lower);
  for (int i = 0; i <= n; ++i) db[i] = T(n) * ((i > 0 ? lower[i - 1] : T(0)) - (i < n ? lower[i] : T(0)));
}

// Thresholds below which a tangent or a cross product is round-off, for
// control points of norm up to `size` (evaluation error grows with the degree).
template <typename T>
struct Tolerances {
  T du, dv, cross;
  Tolerances(int m, int n, T size) {
    const T eps = std::numeric_limits<T>::epsilon();
    du = T(16) * T(m) * eps * size;
    dv = T(16) * T(n) * eps * size;
    cross = T(32) * T(m) * T(n) * eps * size * size;
  }
};

// du x dv normalised; at a collapsed edge, the limit from inside (see the header).
template <typename T>
Row3<T> unit_normal(const Row3<T>& du, const Row3<T>& dv, const Row3<T>& duv, T u, T v,
                    const Tolerances<T>& tol) {
  Row3<T> c = du.cross(dv);
  if (c.norm() <= tol.cross) {
    // Moving inward by e changes du by e duv (when du = 0) or dv by e duv (when dv = 0).
    const T inward_u = u <= T(0.5) ? T(1) : T(-1), inward_v = v <= T(0.5) ? T(1) : T(-1);
    if (du.norm() <= tol.du)
      c = inward_v * duv.cross(dv);
    else if (dv.norm() <= tol.dv)
      c = inward_u * du.cross(duv);
    else
      c.setZero();  // parallel tangents: the limit depends on the direction of approach
  }
  const T len = c.norm();
  return len > tol.cross ? Row3<T>(c / len) : Row3<T>::Zero();
}

// The shared kernel: positions always, the rest when Du is given (then all are).
template <typename T>
void evaluate(const Eigen::Ref<const PatchPoints<T>>& control, int m, int n,
              const Eigen::Ref<const PatchParams<T>>& UV, Eigen::Ref<PatchPoints<T>>& P,
              Eigen::Ref<PatchPoints<T>>* Du, Eigen::Ref<PatchPoints<T>>* Dv, Eigen::Ref<PatchPoints<T>>* Duv,
              Eigen::Ref<PatchPoints<T>>* N) {
  require(m >= 1 && n >= 1 && m <= bezier_max_degree && n <= bezier_max_degree,
          "bezier_patch: degrees must be in 1.." + std::to_string(bezier_max_degree) + ", got (" +
              std::to_string(m) + ", " + std::to_string(n) + ")");
  require(control.rows() == Eigen::Index(m + 1) * (n + 1),
          "bezier_patch: degree (" + std::to_string(m) + ", " + std::to_string(n) + ") needs " +
              std::to_string((m + 1) * (n + 1)) + " control points, got " + std::to_string(control.rows()));
  require(control.allFinite(), "bezier_patch: control points contain NaN or infinite values");
  require(UV.allFinite(), "bezier_patch: uv contains NaN or infinite values");
  const Eigen::Index count = UV.rows();
  require(P.rows() == count && (!Du || (Du->rows() == count && Dv->rows() == count && Duv->rows() == count &&
                                        N->rows() == count)),
          "bezier_patch: outputs must have one row per (u, v)");
  const bool derivatives = Du != nullptr;
  const Tolerances<T> tol(m, n, control.rowwise().norm().maxCoeff());

  parallel_for(count, 2048, [&](Eigen::Index p) {
    const T u = UV(p, 0), v = UV(p, 1);
    T bu[bezier_max_degree + 1], dbu[bezier_max_degree + 1];
    T bv[bezier_max_degree + 1], dbv[bezier_max_degree + 1];
    basis_and_derivative(m, u, bu, dbu);
    basis_and_derivative(n, v, bv, dbv);
    Row3<T> pos = Row3<T>::Zero(), du = pos, dv = pos, duv = pos;
    for (int i = 0; i <= m; ++i) {
      // The v-curves of row i first: sum_j B_j(v) b_ij and its v-derivative.
      Row3<T> r = Row3<T>::Zero(), rv = r;
      for (int j = 0; j <= n; ++j) {
        const auto b = control.row(Eigen::Index(i) * (n + 1) + j);
        r += bv[j] * b;
        if (derivatives) rv += dbv[j] * b;
      }
      pos += bu[i] * r;
      if (derivatives) {
        du += dbu[i] * r;
        dv += bu[i] * rv;
        duv += dbu[i] * rv;
      }
    }
    P.row(p) = pos;
    if (derivatives) {
      Du->row(p) = du;
      Dv->row(p) = dv;
      Duv->row(p) = duv;
      N->row(p) = unit_normal<T>(du, dv, duv, u, v, tol);
    }
  });
}

}  // namespace

template <typename T>
void bezier_patch(const Eigen::Ref<const PatchPoints<T>>& control, int m, int n,
                  const Eigen::Ref<const PatchParams<T>>& UV, Eigen::Ref<PatchPoints<T>> P) {
  evaluate<T>(control, m, n, UV, P, nullptr, nullptr, nullptr, nullptr);
}

template <typename T>
void bezier_patch(const Eigen::Ref<const PatchPoints<T>>& control, int m, int n,
                  const Eigen::Ref<const PatchParams<T>>& UV, Eigen::Ref<PatchPoints<T>> P,
                  Eigen::Ref<PatchPoints<T>> Du, Eigen::Ref<PatchPoints<T>> Dv,
                  Eigen::Ref<PatchPoints<T>> Duv, Eigen::Ref<PatchPoints<T>> N) {
  evaluate<T>(control, m, n, UV, P, &Du, &Dv, &Duv, &N);
}

#define MARIONETTE_INSTANTIATE(T)                                                                     \
  template void bezier_patch<T>(const Eigen::Ref<const PatchPoints<T>>&, int, int,                    \
                                const Eigen::Ref<const PatchParams<T>>&, Eigen::Ref<PatchPoints<T>>); \
  template void bezier_patch<T>(const Eigen::Ref<const PatchPoints<T>>&, int, int,                    \
                                const Eigen::Ref<const PatchParams<T>>&, Eigen::Ref<PatchPoints<T>>,  \
                                Eigen::Ref<PatchPoints<T>>, Eigen::Ref<PatchPoints<T>>,               \
                                Eigen::Ref<PatchPoints<T>>, Eigen::Ref<PatchPoints<T>>);
MARIONETTE_INSTANTIATE(float)
MARIONETTE_INSTANTIATE(double)
#undef MARIONETTE_INSTANTIATE

}  // namespace marionette
