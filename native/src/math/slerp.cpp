#include "marionette/math/slerp.h"

#include <atomic>
#include <cmath>
#include <limits>

#include "marionette/error.h"
#include "marionette/parallel.h"

namespace marionette {

template <typename T>
using QuaternionRows = Eigen::Matrix<T, Eigen::Dynamic, 4, Eigen::RowMajor>;

template <typename T>
void require_unit_quaternions(const Eigen::Ref<const QuaternionRows<T>>& Q, const std::string& what) {
  // Messages are built only on failure: this runs once per input row.
  for (Eigen::Index i = 0; i < Q.rows(); ++i) {
    const auto q = Q.row(i);
    if (!q.allFinite())
      throw invalid_input(what + ": row " + std::to_string(i) + " contains NaN or infinite values");
    const double norm = q.template cast<double>().norm();
    if (std::abs(norm - 1.0) > unit_quaternion_tolerance)
      throw invalid_input(what + ": row " + std::to_string(i) + " is not a unit quaternion (norm " +
                          std::to_string(norm) + ", tolerance " + std::to_string(unit_quaternion_tolerance) +
                          ")");
  }
}

template <typename T>
void slerp(const Eigen::Ref<const QuaternionRows<T>>& A, const Eigen::Ref<const QuaternionRows<T>>& B,
           const Eigen::Ref<const Eigen::Matrix<T, Eigen::Dynamic, 1>>& U, Eigen::Ref<QuaternionRows<T>> Q) {
  const Eigen::Index n = Q.rows();
  auto fits = [n](Eigen::Index rows) { return rows == n || rows == 1; };
  require(fits(A.rows()) && fits(B.rows()) && fits(U.rows()),
          "slerp: a, b and u must have " + std::to_string(n) + " rows or a single one (got " +
              std::to_string(A.rows()) + ", " + std::to_string(B.rows()) + ", " + std::to_string(U.rows()) +
              ")");
  require(U.allFinite(), "slerp: u contains NaN or infinite values");

  // Below this angle lerp's weights equal slerp's to within one ulp.
  const T small = std::sqrt(std::numeric_limits<T>::epsilon());
  const T tolerance = T(unit_quaternion_tolerance);
  const bool a1 = A.rows() == 1, b1 = B.rows() == 1, u1 = U.rows() == 1;
  std::atomic<bool> rejected{false};  // the unit test is fused into the loop; the message comes after it
  parallel_for(n, 8192, [&](Eigen::Index i) {
    Eigen::Matrix<T, 1, 4> a = A.row(a1 ? 0 : i), b = B.row(b1 ? 0 : i);
    const T la = a.norm(), lb = b.norm();
    if (!(std::abs(la - T(1)) <= tolerance && std::abs(lb - T(1)) <= tolerance)) {  // also NaN
      rejected.store(true, std::memory_order_relaxed);
      return;
    }
    a /= la;
    b /= lb;
    if (a.dot(b) < T(0)) b = -b;  // the shorter arc
    const T u = U(u1 ? 0 : i);
    // |a - b| = 2 sin(W/2) and |a + b| = 2 cos(W/2) give W, sin W and cos W accurately at any angle.
    const T d = (a - b).norm(), s = (a + b).norm();
    const T omega = T(2) * std::atan2(d, s);
    T wa = T(1) - u, wb = u;
    if (omega > small) {
      const T sin_omega = d * s / T(2), cos_omega = (s - d) * (s + d) / T(4);
      wb = std::sin(u * omega) / sin_omega;
      wa = std::cos(u * omega) - cos_omega * wb;  // sin((1-u) W) / sin W
    }
    Q.row(i) = wa * a + wb * b;
  });
  if (rejected.load()) {
    require_unit_quaternions<T>(A, "slerp: a");
    require_unit_quaternions<T>(B, "slerp: b");
    throw invalid_input("slerp: a or b is not a unit quaternion");  // a borderline norm, rounded apart
  }
}

#define MARIONETTE_INSTANTIATE(T)                                                                            \
  template void require_unit_quaternions<T>(const Eigen::Ref<const QuaternionRows<T>>&, const std::string&); \
  template void slerp<T>(                                                                                    \
      const Eigen::Ref<const QuaternionRows<T>>&, const Eigen::Ref<const QuaternionRows<T>>&,                \
      const Eigen::Ref<const Eigen::Matrix<T, Eigen::Dynamic, 1>>&, Eigen::Ref<QuaternionRows<T>>);
MARIONETTE_INSTANTIATE(float)
MARIONETTE_INSTANTIATE(double)
#undef MARIONETTE_INSTANTIATE

}  // namespace marionette
