#include "marionette/math/euler_order.h"

#include <gtest/gtest.h>

#include <set>

#include "marionette/error.h"
#include "rotation_testing.h"

using namespace marionette;

TEST(rotations_euler_order, names_round_trip) {
  for (EulerOrder order : rotation_testing::all_orders())
    EXPECT_EQ(euler_order(euler_order_name(order)), order);
  EXPECT_STREQ(euler_order_name(EulerOrder::ZXY), "ZXY");
}

TEST(rotations_euler_order, axes_follow_the_letters_and_their_parity) {
  std::set<std::string> seen;
  for (EulerOrder order : rotation_testing::all_orders()) {
    const EulerAxes a = euler_axes(order);
    const std::string name = euler_order_name(order);
    EXPECT_EQ(name[0] - 'X', a.i);
    EXPECT_EQ(name[1] - 'X', a.j);
    EXPECT_EQ(name[2] - 'X', a.k);
    // even permutations of XYZ are its rotations: (j - i) = 1 mod 3
    EXPECT_EQ(a.odd, (a.j - a.i + 3) % 3 != 1) << name;
    seen.insert(name);
  }
  EXPECT_EQ(seen.size(), 6u);
}

TEST(rotations_euler_order, rejects_unknown_names) {
  for (const char* bad : {"xyz", "XXY", "XY", "", "QUATERNION", "XYZ "})
    EXPECT_THROW(euler_order(bad), invalid_input) << bad;
  try {
    euler_order("xyz");
  } catch (const invalid_input& e) {
    EXPECT_NE(std::string(e.what()).find("XYZ, XZY, YXZ, YZX, ZXY, ZYX"), std::string::npos);
  }
}
