#pragma once
// Sines and cosines of many angles at once, for forward kinematics in solver loops,
// where libm's scalar sincos was a third of the time. fdlibm's kernels (__kernel_sin,
// __kernel_cos, |error| < 1 ulp on [-pi/4, pi/4]) after a Cody-Waite reduction by
// pi/2 in three parts (exact products for |q| < 2^20), written without branches so
// that the loop vectorises (4 wide with FMA on x86-64 CPUs that have AVX2, chosen at load
// time). Angles beyond +-1e5 (or not finite) go to libm.
#include <Eigen/Core>

namespace marionette::ik::detail {

// s[k] = sin(x[k]), c[k] = cos(x[k]) for k < n (x, s and c must not overlap).
void sincos_all(const double* x, double* s, double* c, Eigen::Index n);
// The same in double precision for float angles.
void sincos_all(const float* x, float* s, float* c, Eigen::Index n);

}  // namespace marionette::ik::detail
