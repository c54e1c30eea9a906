#pragma once
// Bernstein basis polynomials B_i^n(u) = C(n, i) u^i (1 - u)^(n - i).
//
// Inline because every curve kernel calls it once per sample.
#include <array>

#include "marionette/math/curve_types.h"

namespace marionette {

namespace detail {
using BinomialTable = std::array<std::array<double, bezier_max_degree + 1>, bezier_max_degree + 1>;
constexpr BinomialTable binomial_table() {
  BinomialTable c{};
  for (int i = 0; i <= bezier_max_degree; ++i) {
    c[i][0] = c[i][i] = 1.0;
    for (int j = 1; j < i; ++j) c[i][j] = c[i - 1][j - 1] + c[i - 1][j];  // Pascal: exact in double
  }
  return c;
}
inline constexpr BinomialTable binomials = binomial_table();  // built at compile time
}  // namespace detail

// Binomial coefficient C(n, k), 0 <= k <= n <= bezier_max_degree, exact in double.
inline double binomial(int n, int k) { return detail::binomials[n][k]; }

// All degree+1 Bernstein polynomials of `degree` (0..bezier_max_degree) at u:
// basis[i] = C(n, i) u^i (1 - u)^(n - i), i = 0..n; `basis` has room for n+1 values.
// Each value is a product of n+1 factors, positive for u in [0, 1], so it carries
// a relative error of about (n + 2) eps and the sum over i is free of the
// cancellation that makes the monomial (power) form unstable at high degree.
template <typename T>
inline void bernstein(int degree, T u, T* basis) {
  const T s = T(1) - u;
  T p = T(1);
  for (int i = 0; i <= degree; ++i) {  // u^i
    basis[i] = p;
    p *= u;
  }
  T q = T(1);
  for (int i = degree; i >= 0; --i) {  // times (1 - u)^(n - i) C(n, i)
    basis[i] *= q * static_cast<T>(binomial(degree, i));
    q *= s;
  }
}

}  // namespace marionette
