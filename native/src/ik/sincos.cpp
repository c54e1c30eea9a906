#include "sincos.h"

#include <algorithm>
#include <cmath>

// Function multiversioning (an ifunc picks the clone when the library loads).
#if defined(__x86_64__) && defined(__GNUC__) && defined(__linux__)
#define MARIONETTE_SINCOS_CLONES __attribute__((target_clones("arch=x86-64-v3", "default")))
#else
#define MARIONETTE_SINCOS_CLONES
#endif

namespace marionette::ik::detail {

MARIONETTE_SINCOS_CLONES
void sincos_all(const double* __restrict x, double* __restrict s, double* __restrict c, Eigen::Index n) {
  constexpr double two_over_pi = 6.36619772367581382433e-01;
  constexpr double pio2_1 = 1.57079632673412561417e+00, pio2_2 = 6.07710050630396597660e-11,
                   pio2_2t = 2.02226624879595063154e-21;
  constexpr double magic = 6755399441055744.0;  // 1.5 * 2^52: (v + magic) - magic rounds v to an integer
  constexpr double S1 = -1.66666666666666324348e-01, S2 = 8.33333333332248946124e-03,
                   S3 = -1.98412698298579493134e-04, S4 = 2.75573137070700676789e-06,
                   S5 = -2.50507602534068634195e-08, S6 = 1.58969099521155010221e-10;
  constexpr double C1 = 4.16666666666666019037e-02, C2 = -1.38888888888741095749e-03,
                   C3 = 2.48015872894767294178e-05, C4 = -2.75573143513906633035e-07,
                   C5 = 2.08757232129817482790e-09, C6 = -1.13596475577881948265e-11;
  for (Eigen::Index k = 0; k < n; ++k) {
    const double v = x[k];
    const double q = (v * two_over_pi + magic) - magic;  // the nearest multiple of pi/2
    const double r = ((v - q * pio2_1) - q * pio2_2) - q * pio2_2t;
    const double z = r * r;
    const double sr = r + r * z * (S1 + z * (S2 + z * (S3 + z * (S4 + z * (S5 + z * S6)))));
    const double cr = 1.0 - 0.5 * z + z * z * (C1 + z * (C2 + z * (C3 + z * (C4 + z * (C5 + z * C6)))));
    // The quadrant q mod 4 from f = q - 4 round(q / 4), in {-2, -1, 0, 1, 2}.
    const double f = q - 4.0 * ((q * 0.25 + magic) - magic);
    const double f2 = f * f;
    const double bs = f2 == 1.0 ? cr : sr, bc = f2 == 1.0 ? sr : cr;  // odd quadrants swap
    // sin < 0 in quadrants 2, 3 (f = +-2, -1); cos < 0 in quadrants 1, 2 (f = 1, +-2).
    s[k] = ((f2 == 4.0) | (f == -1.0) ? -bs : bs);
    c[k] = ((f2 == 4.0) | (f == 1.0) ? -bc : bc);
  }
  for (Eigen::Index k = 0; k < n; ++k)
    if (!(std::abs(x[k]) <= 1e5)) {
      s[k] = std::sin(x[k]);
      c[k] = std::cos(x[k]);
    }
}

void sincos_all(const float* x, float* s, float* c, Eigen::Index n) {
  constexpr Eigen::Index block = 64;
  double xd[block], sd[block], cd[block];
  for (Eigen::Index k0 = 0; k0 < n; k0 += block) {
    const Eigen::Index m = std::min(block, n - k0);
    std::copy(x + k0, x + k0 + m, xd);
    sincos_all(xd, sd, cd, m);
    std::copy(sd, sd + m, s + k0);
    std::copy(cd, cd + m, c + k0);
  }
}

}  // namespace marionette::ik::detail
