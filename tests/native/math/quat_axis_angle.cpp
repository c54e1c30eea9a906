#include "marionette/math/quat_axis_angle.h"

#include <gtest/gtest.h>

#include "marionette/error.h"
#include "rotation_testing.h"

using namespace marionette;
using namespace marionette::rotation_testing;

TEST(rotations_quat_axis_angle, matches_eigen) {
  // Eigen's quaternion of its own AngleAxis, over two full turns of angle
  for (double angle = -2 * pi; angle < 2 * pi; angle += 0.004) {
    const Eigen::AngleAxisd rotation(angle, random_unit_vector());
    const Eigen::Quaterniond e(rotation);
    EXPECT_LT((axis_angle_to_quat(rotation.axis(), angle) - Quat<double>(e.w(), e.x(), e.y(), e.z())).cwiseAbs().maxCoeff(),
              1e-14);
  }
}

TEST(rotations_quat_axis_angle, gives_back_q_itself_not_minus_q) {
  for (int n = 0; n < 1000; ++n) {
    const Quat<double> q = random_unit_quat();  // w of either sign
    const AxisAngle<double> r = quat_to_axis_angle(q);
    EXPECT_GE(r.angle, 0.0);
    EXPECT_LE(r.angle, 2 * pi);
    EXPECT_NEAR(r.axis.norm(), 1.0, 1e-14);
    EXPECT_LT((axis_angle_to_quat(r.axis, r.angle) - q).cwiseAbs().maxCoeff(), 1e-14);
  }
}

TEST(rotations_quat_axis_angle, accurate_at_small_angles_and_half_turns) {
  const Vec3<double> k = Vec3<double>(-2, 1, 0.5).normalized();
  for (double angle : {1e-12, 1e-9, 1e-5, pi - 1e-9, pi, pi + 1e-9, 2 * pi - 1e-9}) {
    const AxisAngle<double> r = quat_to_axis_angle(axis_angle_to_quat(k, angle));
    EXPECT_NEAR(r.angle, angle, angle < 1 ? 1e-14 * angle : 1e-14);  // relative when small
    EXPECT_LT((r.axis - k).norm(), 1e-9);
  }
}

TEST(rotations_quat_axis_angle, plus_and_minus_one) {
  const AxisAngle<double> identity = quat_to_axis_angle(Quat<double>(1, 0, 0, 0));
  EXPECT_EQ(identity.angle, 0.0);
  EXPECT_EQ(identity.axis, Vec3<double>::UnitY());  // Blender's default axis
  const AxisAngle<double> full_turn = quat_to_axis_angle(Quat<double>(-1, 0, 0, 0));
  EXPECT_NEAR(full_turn.angle, 2 * pi, 1e-14);
}

TEST(rotations_quat_axis_angle, batches) {
  RotationRows<double> axis(3, 3), angle(1, 1), q(3, 4);
  axis << 1, 0, 0, 0, 2, 0, 0, 0, -3;
  angle << 0.5;
  axis_angle_to_quat<double>(axis, angle, q);
  for (int n = 0; n < 3; ++n) EXPECT_NEAR(q.row(n).norm(), 1.0, 1e-14);
  EXPECT_NEAR(q(2, 3), -std::sin(0.25), 1e-16);
  RotationRows<double> back_axis(3, 3), back_angle(3, 1);
  quat_to_axis_angle<double>(q, back_axis, back_angle);
  EXPECT_NEAR(back_angle(1, 0), 0.5, 1e-14);
  EXPECT_LT((back_axis.row(2) - Eigen::RowVector3d(0, 0, -1)).norm(), 1e-14);
  q(1, 0) = 2;  // not unit
  EXPECT_THROW(quat_to_axis_angle<double>(q, back_axis, back_angle), invalid_input);
  axis.row(1).setZero();
  EXPECT_THROW(axis_angle_to_quat<double>(axis, angle, q), invalid_input);
}
