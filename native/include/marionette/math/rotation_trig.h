#pragma once
// Sine, cosine and atan2 over arrays, for the batch rotation kernels, where
// libm's scalar calls would dominate. Branch-free, so the loops vectorise; the
// library carries AVX-512 and AVX2+FMA clones besides the baseline one and the
// CPU picks at load time (GCC target_clones).
//
// Accuracy (checked against libm in the tests): within 2 ulp for sin and cos,
// 3 ulp for atan2. sin/cos reduce x by multiples of pi/2 with a three-part Cody-Waite
// constant (exact for |x| < 1e5; larger |x| go to libm) and sum the Taylor
// series to x^17 / x^18 on [-pi/4, pi/4], whose first omitted terms are below
// 2^-62. atan2 folds (y, x) into t in [0, 1], reduces t > tan(pi/12) by
// atan t = pi/6 + atan((sqrt3 t - 1) / (sqrt3 + t)), and sums the Taylor
// series to t^25 (first omitted term below 2^-54 relative), then restores the
// octant; signed zeros give atan2's quadrants (atan2(+-0, -0) = +-pi).
#include <cstddef>

namespace marionette {

// s[n] = sin(x[n]), c[n] = cos(x[n]) for n < count. x must be finite.
void sincos_block(const double* x, double* s, double* c, std::ptrdiff_t count);

// angle[n] = atan2(y[n], x[n]) in [-pi, pi] for n < count. y, x must be finite.
void atan2_block(const double* y, const double* x, double* angle, std::ptrdiff_t count);

}  // namespace marionette
