#include "marionette/math/rotation_trig.h"

#include <cmath>

namespace marionette {

namespace {

// Constants as hi + lo pairs where the last bit matters.
constexpr double pi = 0x1.921fb54442d18p+1, pi_lo = 0x1.1a62633145c07p-53;
constexpr double half_pi = 0x1.921fb54442d18p+0, half_pi_lo = 0x1.1a62633145c07p-54;
constexpr double two_over_pi = 0x1.45f306dc9c883p-1;
// pi/2 = pio2_1 + pio2_2 + pio2_3, the first two with 33 significant bits, so
// that k * pio2_1 and k * pio2_2 are exact for |k| < 2^20.
constexpr double pio2_1 = 0x1.921fb544p+0, pio2_2 = 0x1.0b4611a6p-34, pio2_3 = 0x1.3198a2e037073p-69;
constexpr double reduction_limit = 1e5;
// (v + 1.5 2^52) - 1.5 2^52 rounds v to the nearest integer (|v| < 2^51).
constexpr double round_magic = 0x1.8p52;
constexpr double sqrt3 = 0x1.bb67ae8584caap+0, sqrt3_lo = 0x1.cec95d0b5c1e3p-54;
constexpr double tan_pi_12 = 0x1.126145e9ecd56p-2;  // 2 - sqrt 3
constexpr double pi_6 = 0x1.0c152382d7366p-1, pi_6_lo = -0x1.ee6913347c2a6p-55;

inline double nearest_integer(double v) { return (v + round_magic) - round_magic; }

inline void sincos_kernel(double x, double& s, double& c) {
  const double k = nearest_integer(x * two_over_pi);
  const double r = ((x - k * pio2_1) - k * pio2_2) - k * pio2_3;  // in [-pi/4, pi/4]
  const double z = r * r;
  // Taylor coefficients (-1)^m / (2m+1)! and (-1)^m / (2m)!, Horner in z = r^2.
  const double ps = -1.0 / 6 + z * (1.0 / 120 + z * (-1.0 / 5040 + z * (1.0 / 362880 + z * (-1.0 / 39916800 +
                    z * (1.0 / 6227020800 + z * (-1.0 / 1307674368000 + z * (1.0 / 355687428096000)))))));
  const double pc = 1.0 / 24 + z * (-1.0 / 720 + z * (1.0 / 40320 + z * (-1.0 / 3628800 + z * (1.0 / 479001600 +
                    z * (-1.0 / 87178291200 + z * (1.0 / 20922789888000 + z * (-1.0 / 6402373705728000)))))));
  const double sr = r + r * z * ps;
  const double cr = (1 - 0.5 * z) + z * z * pc;
  // The quadrant k mod 4, as q in {-2, -1, 0, 1, 2}: sin x = s, c, -s, -c for q = 0, 1, +-2, -1.
  const double q = k - 4 * nearest_integer(k * 0.25);
  const bool odd = (q == 1) | (q == -1), half_turn = (q == 2) | (q == -2);
  const double bs = odd ? cr : sr, bc = odd ? sr : cr;
  s = (half_turn | (q == -1)) ? -bs : bs;
  c = (half_turn | (q == 1)) ? -bc : bc;
}

inline double atan2_kernel(double y, double x) {
  const double ax = std::abs(x), ay = std::abs(y);
  const bool steep = ay > ax;  // fold into the first octant: t = min / max
  const double num = steep ? ax : ay, den = steep ? ay : ax;
  const double t = den > 0 ? num / den : 0;
  const bool far = t > tan_pi_12;
  const double u = far ? ((sqrt3 * t - 1) + sqrt3_lo * t) / (sqrt3 + t) : t;  // |u| <= tan(pi/12)
  const double z = u * u;
  // Taylor coefficients (-1)^m / (2m+1), m = 1..12.
  const double p = -1.0 / 3 + z * (1.0 / 5 + z * (-1.0 / 7 + z * (1.0 / 9 + z * (-1.0 / 11 + z * (1.0 / 13 +
                   z * (-1.0 / 15 + z * (1.0 / 17 + z * (-1.0 / 19 + z * (1.0 / 21 + z * (-1.0 / 23 +
                   z * (1.0 / 25)))))))))));
  double a = (far ? pi_6 : 0.0) + ((u + u * z * p) + (far ? pi_6_lo : 0.0));
  a = steep ? (half_pi - a) + half_pi_lo : a;
  a = std::copysign(1.0, x) < 0 ? (pi - a) + pi_lo : a;
  return std::copysign(1.0, y) < 0 ? -a : a;
}

__attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
void sincos_vector(const double* __restrict x, double* __restrict s, double* __restrict c, std::ptrdiff_t count) {
  for (std::ptrdiff_t n = 0; n < count; ++n) sincos_kernel(x[n], s[n], c[n]);
}

__attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
void atan2_vector(const double* __restrict y, const double* __restrict x, double* __restrict angle,
                  std::ptrdiff_t count) {
  for (std::ptrdiff_t n = 0; n < count; ++n) angle[n] = atan2_kernel(y[n], x[n]);
}

}  // namespace

void sincos_block(const double* x, double* s, double* c, std::ptrdiff_t count) {
  sincos_vector(x, s, c, count);
  for (std::ptrdiff_t n = 0; n < count; ++n)
    if (!(std::abs(x[n]) < reduction_limit)) {
      s[n] = std::sin(x[n]);
      c[n] = std::cos(x[n]);
    }
}

void atan2_block(const double* y, const double* x, double* angle, std::ptrdiff_t count) {
  atan2_vector(y, x, angle, count);
}

}  // namespace marionette
