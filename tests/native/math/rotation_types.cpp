#include "marionette/math/rotation_types.h"

#include <gtest/gtest.h>

#include "rotation_testing.h"

using namespace marionette;
using marionette::rotation_testing::pi;

TEST(rotations_rotation_types, wrap_angle_lands_in_minus_pi_pi) {
  EXPECT_EQ(wrap_angle(-pi), pi);
  EXPECT_EQ(wrap_angle(pi), pi);
  EXPECT_EQ(wrap_angle(0.5), 0.5);
  for (int n = 0; n < 1000; ++n) {
    const double x = rotation_testing::uniform(-3 * pi + 1e-9, 3 * pi);
    const double w = wrap_angle(x);
    EXPECT_GT(w, -pi);
    EXPECT_LE(w, pi);
    EXPECT_NEAR(std::remainder(w - x, 2 * pi), 0.0, 1e-14);
  }
  EXPECT_EQ(wrap_angle(-pi_v<float>), pi_v<float>);
}

TEST(rotations_rotation_types, tolerances_suit_each_precision) {
  EXPECT_GT(rotation_tolerance<float>(), 100 * std::numeric_limits<float>::epsilon());
  EXPECT_GT(rotation_tolerance<double>(), 20 * float(std::numeric_limits<float>::epsilon()))
      << "float64 arrays holding float32 data must pass";
  EXPECT_LT(rotation_tolerance<double>(), rotation_tolerance<float>());
  EXPECT_GT(min_axis_length<float>(), 0.0f);
  EXPECT_GT(min_axis_length<double>() * min_axis_length<double>(), 0.0);
}
