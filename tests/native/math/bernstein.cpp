// Bernstein basis against closed forms (lgamma), the de Casteljau triangle
// B_i^r = (1-s) B_i^(r-1) + s B_(i-1)^(r-1) run in long double (a different
// algorithm), exact binomials, and the partition-of-unity / linear-precision identities.
#include "marionette/math/bernstein.h"
#include "marionette/math/curve_types.h"
#include "bernstein_reference.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "curve_testing.h"

using namespace marionette;
using curve_testing::uniform;

TEST(bernstein, matches_the_closed_form_and_sums_to_one) {
  double basis[bezier_max_degree + 1];
  for (int trial = 0; trial < 2000; ++trial) {
    const int n = curve_testing::uniform_int(0, bezier_max_degree);
    const double u = trial < 4 ? double(trial % 2) : uniform(0, 1);
    bernstein_basis(n, u, basis);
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

TEST(bernstein, is_symmetric_under_u_to_one_minus_u) {
  double a[bezier_max_degree + 1], b[bezier_max_degree + 1];
  for (int trial = 0; trial < 500; ++trial) {
    const int n = curve_testing::uniform_int(1, 30);
    const double u = uniform(0, 1);
    bernstein_basis(n, u, a);
    bernstein_basis(n, 1.0 - u, b);
    for (int i = 0; i <= n; ++i) EXPECT_NEAR(a[i], b[n - i], 1e-14);
  }
}

TEST(bernstein, float_is_close_to_double) {
  float f[bezier_max_degree + 1];
  double d[bezier_max_degree + 1];
  for (int trial = 0; trial < 500; ++trial) {
    const int n = curve_testing::uniform_int(1, 30);
    const float u = static_cast<float>(uniform(0, 1));
    bernstein_basis(n, u, f);
    bernstein_basis(n, static_cast<double>(u), d);
    for (int i = 0; i <= n; ++i) EXPECT_NEAR(f[i], d[i], 1e-5 * std::max(d[i], 1e-2));
  }
}

using LD = long double;

TEST(bernstein, binomials_are_exact) {
  // C(n, i) by the multiplicative formula in 128-bit integers (exact), rounded to double.
  for (int n = 0; n <= bernstein_max_degree; ++n) {
    unsigned __int128 c = 1;
    for (int i = 0; i <= n; ++i) {
      EXPECT_EQ(binomial(n, i), static_cast<double>(static_cast<unsigned long long>(c)))
          << n << " " << i;
      c = c * (n - i) / (i + 1);
    }
  }
  EXPECT_EQ(binomial(63, 31), 916312070471295267.0);
  EXPECT_EQ(binomial(10, 3), 120.0);
}

TEST(bernstein, matches_long_double_triangle_at_every_degree) {
  std::mt19937 gen(3);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  double worst = 0;
  for (int n = 1; n <= bernstein_max_degree; ++n) {
    for (int trial = 0; trial < 40; ++trial) {
      const double s = trial == 0 ? 0.0 : trial == 1 ? 1.0 : trial == 2 ? 1e-9 : unit(gen);
      double b[64];
      bernstein_basis(n, s, b);
      const std::vector<LD> want = triangle_basis(n, s);
      for (int i = 0; i <= n; ++i) {
        // Relative error O(n eps) for every value that does not underflow.
        if (want[i] < 1e-290L) continue;
        const double rel = static_cast<double>(std::fabs((b[i] - want[i]) / want[i]));
        worst = std::max(worst, rel);
        ASSERT_LE(rel, 4 * n * 2.3e-16) << "n=" << n << " i=" << i << " s=" << s;
      }
    }
  }
  EXPECT_GT(worst, 0.0);  // the comparison is live, not vacuous
}

TEST(bernstein, extrapolates_like_the_triangle) {
  // Outside [0, 1] de Casteljau is still valid (affine combinations); compare absolutely.
  for (int n : {1, 2, 3, 5, 8}) {
    for (double s : {-0.75, -0.1, 1.2, 1.6}) {
      double b[64];
      bernstein_basis(n, s, b);
      const std::vector<LD> want = triangle_basis(n, s);
      LD scale = 0;
      for (LD x : want) scale = std::max(scale, std::fabs(x));
      for (int i = 0; i <= n; ++i)
        EXPECT_NEAR(b[i], static_cast<double>(want[i]), 1e-14 * static_cast<double>(scale))
            << n << " " << s;
    }
  }
}

TEST(bernstein, partition_of_unity_and_linear_precision) {
  std::mt19937 gen(5);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int n = 1; n <= 63; ++n) {
    const double s = unit(gen);
    double b[64];
    bernstein_basis(n, s, b);
    double sum = 0, lin = 0;
    for (int i = 0; i <= n; ++i) {
      EXPECT_GE(b[i], 0.0);
      sum += b[i];
      lin += b[i] * i / n;
    }
    EXPECT_NEAR(sum, 1.0, 64 * n * 1e-16);
    EXPECT_NEAR(lin, s, 64 * n * 1e-16);
  }
}

TEST(bernstein, vector_lanes_equal_scalar_evaluation) {
  typedef float Vec __attribute__((vector_size(16)));
  const Vec s = {0.0f, 0.25f, 0.6f, 1.0f};
  for (int n : {1, 3, 7, 20}) {
    Vec b[64];
    bernstein_basis<Vec, float>(n, s, b);
    for (int l = 0; l < 4; ++l) {
      float want[64];
      bernstein_basis(n, s[l], want);
      for (int i = 0; i <= n; ++i) EXPECT_EQ(b[i][l], want[i]) << n << " " << l << " " << i;
    }
  }
}
