#include "marionette/math/rotation_checks.h"

#include <gtest/gtest.h>

#include "rotation_testing.h"

using namespace marionette;
using namespace marionette::rotation_testing;

TEST(rotations_rotation_checks, rotation_defect) {
  for (int n = 0; n < 100; ++n) EXPECT_LT(rotation_defect(random_rotation()), 1e-14);
  const Mat3<double> R = random_rotation();
  EXPECT_NEAR(rotation_defect(Mat3<double>(R * 1.001)), 1.001 * 1.001 * 1.001 - 1, 1e-12);  // det
  EXPECT_NEAR(rotation_defect(Mat3<double>(-R)), 2.0, 1e-14);  // a reflection: det -1
  Mat3<double> S = R;
  S(1, 1) = std::nan("");
  EXPECT_TRUE(std::isnan(rotation_defect(S)));
  EXPECT_FALSE(valid_input<RotationInput::rotation>(S));
  EXPECT_TRUE(valid_input<RotationInput::rotation>(R));
}

TEST(rotations_rotation_checks, inputs_by_kind) {
  const Quat<double> unit = random_unit_quat();
  EXPECT_TRUE(valid_input<RotationInput::unit_quat>(unit));
  EXPECT_TRUE(valid_input<RotationInput::unit_quat>(Quat<double>(unit * (1 + 9e-6))));
  EXPECT_FALSE(valid_input<RotationInput::unit_quat>(Quat<double>(unit * (1 + 2e-5))));
  EXPECT_TRUE(valid_input<RotationInput::unit_quat>(Quat<float>((unit * (1 + 9e-5)).cast<float>())));
  EXPECT_FALSE(valid_input<RotationInput::unit_quat>(Quat<float>((unit * (1 + 2e-4)).cast<float>())));
  EXPECT_TRUE(valid_input<RotationInput::finite>(Vec3<double>(1e300, 0, -1)));
  EXPECT_FALSE(valid_input<RotationInput::finite>(Vec3<double>(INFINITY, 0, -1)));
  EXPECT_FALSE(valid_input<RotationInput::axis>(Vec3<double>::Zero()));
  EXPECT_FALSE(valid_input<RotationInput::axis>(Vec3<float>(1e-20f, 0, 0)));
  EXPECT_TRUE(valid_input<RotationInput::axis>(Vec3<double>(1e-20, 0, 0)));
  EXPECT_FALSE(valid_input<RotationInput::nonzero>(Quat<double>::Zero()));
}

TEST(rotations_rotation_checks, messages_name_the_item_and_the_reason) {
  const auto message = [](auto&& reject) {
    try {
      reject();
    } catch (const invalid_input& e) {
      return std::string(e.what());
    }
    return std::string("no exception");
  };
  EXPECT_EQ(message([] { reject_input<RotationInput::unit_quat>("q", 7, Quat<double>(2, 0, 0, 0)); }),
            "q[7] is not a unit quaternion: |q| = 2 differs from 1 by more than 1e-05 (normalise it first)");
  EXPECT_EQ(message([] { reject_input<RotationInput::axis>("axis", 0, Vec3<double>::Zero()); }),
            "axis[0] has zero length: a rotation axis needs a direction");
  EXPECT_EQ(message([] { reject_input<RotationInput::rotation>("R", 3, Mat3<double>::Constant(std::nan(""))); }),
            "R[3] contains NaN or infinite values");
  EXPECT_NE(message([] { reject_input<RotationInput::rotation>("R", 3, Mat3<double>(2 * Mat3<double>::Identity())); })
                .find("is not a rotation matrix"),
            std::string::npos);
}

TEST(rotations_rotation_checks, shapes_and_broadcasting) {
  EXPECT_NO_THROW(require_batch_shape("x", 5, 3, -1, 3));
  EXPECT_NO_THROW(require_batch_shape("x", 5, 3, 5, 3));
  EXPECT_THROW(require_batch_shape("x", 5, 3, 4, 3), invalid_input);
  EXPECT_THROW(require_batch_shape("x", 5, 4, -1, 3), invalid_input);
  EXPECT_EQ(broadcast_rows("f", 1, 7), 7);
  EXPECT_EQ(broadcast_rows("f", 7, 1), 7);
  EXPECT_EQ(broadcast_rows("f", 7, 7), 7);
  EXPECT_EQ(broadcast_rows("f", 0, 1), 0);
  EXPECT_THROW(broadcast_rows("f", 2, 7), invalid_input);
}
