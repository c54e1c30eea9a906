#include "marionette/math/rotation_trig.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "rotation_testing.h"

using namespace marionette;
using marionette::rotation_testing::pi;
using marionette::rotation_testing::uniform;

namespace {

double ulps(double got, double want) {
  if (got == want) return 0;
  return std::abs(got - want) / std::abs(std::nextafter(want, INFINITY) - want);
}

// Angles spread over many magnitudes, plus the quadrant boundaries and the fallback range.
std::vector<double> test_angles() {
  std::vector<double> x;
  for (int n = 0; n < 100000; ++n) x.push_back(uniform(-1, 1) * std::pow(10.0, uniform(-12, 5.5)));
  for (int k = -40; k <= 40; ++k)
    for (double d : {0.0, 1e-12, -1e-12}) x.push_back(k * pi / 4 + d);
  for (double v : {0.0, -0.0, 1e-300, -1e-300, 99999.9, 100000.0, -100000.0, 3e6, 1e15}) x.push_back(v);
  return x;
}

}  // namespace

TEST(rotations_rotation_trig, sincos_within_2_ulp_of_libm) {
  const std::vector<double> x = test_angles();
  std::vector<double> s(x.size()), c(x.size());
  sincos_block(x.data(), s.data(), c.data(), std::ptrdiff_t(x.size()));
  double worst_s = 0, worst_c = 0;
  for (size_t n = 0; n < x.size(); ++n) {
    // near a zero of sin or cos the result's own ulp shrinks: count ulps of 1 there
    const double ss = std::sin(x[n]), cc = std::cos(x[n]);
    worst_s = std::max(worst_s, std::abs(ss) < 1e-3 ? std::abs(s[n] - ss) / 2.2e-16 : ulps(s[n], ss));
    worst_c = std::max(worst_c, std::abs(cc) < 1e-3 ? std::abs(c[n] - cc) / 2.2e-16 : ulps(c[n], cc));
  }
  EXPECT_LE(worst_s, 2.0);
  EXPECT_LE(worst_c, 2.0);
  double s0, c0, zero = 0.0;
  sincos_block(&zero, &s0, &c0, 1);
  EXPECT_EQ(s0, 0.0);
  EXPECT_EQ(c0, 1.0);
}

TEST(rotations_rotation_trig, atan2_within_3_ulp_of_libm_in_every_quadrant) {
  std::vector<double> y, x;
  for (int n = 0; n < 100000; ++n) {
    y.push_back(uniform(-1, 1) * std::pow(10.0, uniform(-8, 8)));
    x.push_back(uniform(-1, 1) * std::pow(10.0, uniform(-8, 8)));
  }
  for (double t : {0.0, 1e-20, 2 - std::sqrt(3.0), 0.2679491924311227, 0.26794919243112275, 1.0, 1e20})
    for (double sy : {1.0, -1.0})
      for (double sx : {1.0, -1.0}) {
        y.push_back(sy * t);
        x.push_back(sx * 1.0);
        y.push_back(sy * 1.0);
        x.push_back(sx * t);
      }
  for (double a : {0.0, -0.0})
    for (double b : {0.0, -0.0}) {  // signed zeros select atan2's quadrant
      y.push_back(a);
      x.push_back(b);
    }
  std::vector<double> got(y.size());
  atan2_block(y.data(), x.data(), got.data(), std::ptrdiff_t(y.size()));
  double worst = 0;
  for (size_t n = 0; n < y.size(); ++n) {
    const double want = std::atan2(y[n], x[n]);
    worst = std::max(worst, ulps(got[n], want));
    if (want == 0) EXPECT_EQ(std::signbit(got[n]), std::signbit(want)) << y[n] << " " << x[n];
  }
  EXPECT_LE(worst, 3.0);
}
