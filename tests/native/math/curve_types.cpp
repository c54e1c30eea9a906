#include "marionette/math/curve_types.h"

#include <gtest/gtest.h>

// Row-major storage is what lets the bindings view (P, d) numpy arrays without a copy.
TEST(curves_curve_types, points_are_row_major_and_degrees_cover_the_course) {
  EXPECT_TRUE(marionette::CurveRows<double>::IsRowMajor);
  EXPECT_TRUE(marionette::CurveRows<float>::IsRowMajor);
  EXPECT_GE(marionette::bezier_max_degree, 30);
}
