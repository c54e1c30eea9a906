#pragma once
// Bernstein basis B_i^n(s) = C(n,i) s^i (1-s)^(n-i), i = 0..n: the one
// implementation behind the Bezier curves, patches and the FFD volume.
//
// Stability: every value is a product of powers of s and (1-s) times an exact
// binomial, so for s in [0, 1] all factors are non-negative and the relative
// error of each B_i is O(n eps) whatever the degree; there is no cancellation,
// unlike the monomial form. Outside [0, 1] the same products stay accurate term
// by term (the sum may then cancel, as the polynomial itself is ill-conditioned there).
// Inline because every curve and volume kernel calls it once per sample.
#include <cstdint>

namespace marionette {

inline constexpr int bernstein_max_degree = 63;

namespace detail {
struct BinomialTable {
  double c[bernstein_max_degree + 1][bernstein_max_degree + 1];
};
// Pascal's triangle in uint64 (exact: C(63, 31) < 2^63), rounded once to double.
constexpr BinomialTable make_binomial_table() {
  BinomialTable t{};
  std::uint64_t row[bernstein_max_degree + 1] = {1};
  for (int n = 0; n <= bernstein_max_degree; ++n) {
    for (int i = n; i > 0; --i) row[i] += row[i - 1];
    for (int i = 0; i <= n; ++i) t.c[n][i] = static_cast<double>(row[i]);
  }
  return t;
}
inline constexpr BinomialTable binomial_table = make_binomial_table();
}  // namespace detail

// Binomial coefficient C(n, i) for 0 <= i <= n <= 63 (correctly rounded to double).
constexpr double binomial(int n, int i) { return detail::binomial_table.c[n][i]; }

// The n + 1 Bernstein values of degree n (0 <= n <= 63, not checked) at s:
//   s    the parameter: a floating-point scalar E, or a GCC/Clang vector of E
//        (one parameter per lane: the FFD kernel evaluates many vertices at once)
//   out  n + 1 values, out[i] = B_i^n(s)
template <typename T, typename E = T>
inline void bernstein_basis(int n, const T& s, T* out) {
  // First out[i] = s^i, then multiply in C(n,i) (1-s)^(n-i) from the top down.
  const T one = T{} + 1, t = one - s;
  out[0] = one;
  for (int i = 1; i <= n; ++i) out[i] = out[i - 1] * s;
  T q = one;
  for (int i = n; i >= 0; --i) {
    out[i] *= static_cast<E>(binomial(n, i)) * q;
    q *= t;
  }
}

}  // namespace marionette
