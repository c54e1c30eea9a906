#include "marionette/math/slerp.h"

#include <cmath>
#include <limits>

#include "marionette/error.h"

namespace marionette {

template <typename T>
using QuaternionRows = Eigen::Matrix<T, Eigen::Dynamic, 4, Eigen::RowMajor>;

template <typename T>
void require_unit_quaternions(const Eigen::Ref<const QuaternionRows<T>>& Q, const std::string& what) {
  for (Eigen::Index i = 0; i < Q.rows(); ++i) {
    const auto q = Q.row(i);
    require(q.allFinite(), what + ": row " + std::to_string(i) + " contains NaN or infinite values");
    const double norm = q.template cast<double>().norm();
    require(std::abs(norm - 1.0) <= unit_quaternion_tolerance,
            what + ": row " + std::to_string(i) + " is not a unit quaternion (norm " +
                std::to_string(norm) + ", tolerance " + std::to_string(unit_quaternion_tolerance) + ")");
  }
}

template <typename T>
void slerp(const Eigen::Ref<const QuaternionRows<T>>& A, const Eigen::Ref<const QuaternionRows<T>>& B,
           const Eigen::Ref<const Eigen::Matrix<T, Eigen::Dynamic, 1>>& U,
           Eigen::Ref<QuaternionRows<T>> Q) {
  const Eigen::Index n = Q.rows();
  auto fits = [n](Eigen::Index rows) { return rows == n || rows == 1; };
  require(fits(A.rows()) && fits(B.rows()) && fits(U.rows()),
          "slerp: a, b and u must have " + std::to_string(n) + " rows or a single one (got " +
              std::to_string(A.rows()) + ", " + std::to_string(B.rows()) + ", " +
              std::to_string(U.rows()) + ")");
  require(U.allFinite(), "slerp: u contains NaN or infinite values");
  require_unit_quaternions<T>(A, "slerp: a");
  require_unit_quaternions<T>(B, "slerp: b");

  // Below this angle lerp's weights equal slerp's to within one ulp.
  const T small = std::sqrt(std::numeric_limits<T>::epsilon());
  const bool a1 = A.rows() == 1, b1 = B.rows() == 1, u1 = U.rows() == 1;
#pragma omp parallel for schedule(static) if (n > 8192)
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Matrix<T, 1, 4> a = A.row(a1 ? 0 : i).normalized();
    Eigen::Matrix<T, 1, 4> b = B.row(b1 ? 0 : i).normalized();
    if (a.dot(b) < T(0)) b = -b;  // the shorter arc
    const T u = U(u1 ? 0 : i);
    const T omega = T(2) * std::atan2((a - b).norm(), (a + b).norm());
    T wa = T(1) - u, wb = u;
    if (omega > small) {
      const T s = std::sin(omega);
      wa = std::sin((T(1) - u) * omega) / s;
      wb = std::sin(u * omega) / s;
    }
    Q.row(i) = wa * a + wb * b;
  }
}

#define MARIONETTE_INSTANTIATE(T)                                                                  \
  template void require_unit_quaternions<T>(const Eigen::Ref<const QuaternionRows<T>>&,            \
                                            const std::string&);                                    \
  template void slerp<T>(const Eigen::Ref<const QuaternionRows<T>>&,                               \
                         const Eigen::Ref<const QuaternionRows<T>>&,                               \
                         const Eigen::Ref<const Eigen::Matrix<T, Eigen::Dynamic, 1>>&,             \
                         Eigen::Ref<QuaternionRows<T>>);
MARIONETTE_INSTANTIATE(float)
MARIONETTE_INSTANTIATE(double)
#undef MARIONETTE_INSTANTIATE

}  // namespace marionette
