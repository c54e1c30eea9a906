#include "marionette/math/bezier_matrix.h"

#include "curve_detail.h"
#include "marionette/math/bernstein.h"

namespace marionette {

template <typename T>
void bezier_matrix(int degree, CurveRows<T>& M) {
  curve_detail::require_degree(degree, 0, "bezier_matrix");
  M = CurveRows<T>::Zero(degree + 1, degree + 1);
  // B_i^n(u) = C(n, i) u^i sum_k C(n-i, k) (-u)^k, and C(n, i) C(n-i, j-i) = C(n, j) C(j, i).
  for (int i = 0; i <= degree; ++i)
    for (int j = i; j <= degree; ++j)
      M(i, j) = static_cast<T>(((j - i) % 2 ? -1.0 : 1.0) * binomial(degree, j) * binomial(j, i));
}

template void bezier_matrix<float>(int, CurveRows<float>&);
template void bezier_matrix<double>(int, CurveRows<double>&);

}  // namespace marionette
