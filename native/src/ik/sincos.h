#pragma once
// Sines and cosines of many angles at once, for forward kinematics in solver loops,
// where libm's scalar sincos was a third of the time. fdlibm's kernels (__kernel_sin,
// __kernel_cos, |error| < 1 ulp on [-pi/4, pi/4]) after a Cody-Waite reduction by
// pi/2 in three parts (exact products for |q| < 2^20), written without branches so
// that the loop vectorises. Angles beyond +-1e5 (or not finite) go to libm.
#include <Eigen/Core>

#include <cmath>

namespace marionette::ik::detail {

// s[k] = sin(x[k]), c[k] = cos(x[k]) for k < n; computed in double for float too.
template <typename T>
void sincos_all(const T* __restrict x, T* __restrict s, T* __restrict c, Eigen::Index n) {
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
    const double v = double(x[k]);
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
    s[k] = T((f2 == 4.0) | (f == -1.0) ? -bs : bs);
    c[k] = T((f2 == 4.0) | (f == 1.0) ? -bc : bc);
  }
  for (Eigen::Index k = 0; k < n; ++k)
    if (!(std::abs(double(x[k])) <= 1e5)) {
      s[k] = std::sin(x[k]);
      c[k] = std::cos(x[k]);
    }
}

}  // namespace marionette::ik::detail
