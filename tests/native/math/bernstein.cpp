#include "marionette/math/bernstein.h"

#include <gtest/gtest.h>

#include <cmath>

#include "curve_testing.h"

using namespace marionette;
using curve_testing::uniform;

TEST(curves_bernstein, binomial_matches_the_product_formula) {
  for (int n = 0; n <= bezier_max_degree; ++n)
    for (int k = 0; k <= n; ++k) {
      long double c = 1;  // C(n, k) = prod_{j=1..k} (n - k + j) / j, exact in long double here
      for (int j = 1; j <= k; ++j) c = c * (n - k + j) / j;
      EXPECT_EQ(binomial(n, k), static_cast<double>(std::round(c))) << n << " " << k;
    }
}

TEST(curves_bernstein, matches_the_closed_form_and_sums_to_one) {
  double basis[bezier_max_degree + 1];
  for (int trial = 0; trial < 2000; ++trial) {
    const int n = curve_testing::uniform_int(0, bezier_max_degree);
    const double u = trial < 4 ? double(trial % 2) : uniform(0, 1);
    bernstein(n, u, basis);
    long double sum = 0;
    for (int i = 0; i <= n; ++i) {
      const long double want = std::exp(std::lgamma(n + 1.0L) - std::lgamma(i + 1.0L) - std::lgamma(n - i + 1.0L)) *
                               std::pow(static_cast<long double>(u), i) *
                               std::pow(1.0L - static_cast<long double>(u), n - i);
      EXPECT_NEAR(basis[i], static_cast<double>(want), 1e-13 * std::max(1.0L, want)) << n << " " << i << " " << u;
      EXPECT_GE(basis[i], 0.0);
      sum += basis[i];
    }
    EXPECT_NEAR(static_cast<double>(sum), 1.0, 1e-14 * (n + 1));
  }
}

TEST(curves_bernstein, is_symmetric_under_u_to_one_minus_u) {
  double a[bezier_max_degree + 1], b[bezier_max_degree + 1];
  for (int trial = 0; trial < 500; ++trial) {
    const int n = curve_testing::uniform_int(1, 30);
    const double u = uniform(0, 1);
    bernstein(n, u, a);
    bernstein(n, 1.0 - u, b);
    for (int i = 0; i <= n; ++i) EXPECT_NEAR(a[i], b[n - i], 1e-14);
  }
}

TEST(curves_bernstein, float_is_close_to_double) {
  float f[bezier_max_degree + 1];
  double d[bezier_max_degree + 1];
  for (int trial = 0; trial < 500; ++trial) {
    const int n = curve_testing::uniform_int(1, 30);
    const float u = static_cast<float>(uniform(0, 1));
    bernstein(n, u, f);
    bernstein(n, static_cast<double>(u), d);
    for (int i = 0; i <= n; ++i) EXPECT_NEAR(f[i], d[i], 1e-5 * std::max(d[i], 1e-2));
  }
}
