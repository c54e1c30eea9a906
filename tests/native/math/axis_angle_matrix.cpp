#include "marionette/math/axis_angle_matrix.h"

#include <gtest/gtest.h>

#include "marionette/error.h"
#include "rotation_testing.h"

using namespace marionette;
using namespace marionette::rotation_testing;

TEST(rotations_axis_angle_matrix, matches_eigen_angle_axis) {
  for (int n = 0; n < 1000; ++n) {
    const Vec3<double> k = random_unit_vector();
    const double angle = uniform(-2 * pi, 2 * pi);
    const Mat3<double> R = axis_angle_to_matrix(k, angle);
    EXPECT_LT(max_abs_difference(R, Eigen::AngleAxisd(angle, k).toRotationMatrix()), 1e-14);
    EXPECT_LT((R * k - k).norm(), 1e-14) << "the axis is fixed";
    EXPECT_NEAR(R.trace(), 1 + 2 * std::cos(angle), 1e-14);
  }
}

TEST(rotations_axis_angle_matrix, keeps_precision_for_tiny_angles) {
  // 1 - cos(1e-9) is 5e-19, lost in 1 - c; its weight in the off-diagonal k k^T (1 - c) term must survive.
  const Vec3<double> k = Vec3<double>(1, 2, 3).normalized();
  const double angle = 1e-9;
  const Mat3<double> R = axis_angle_to_matrix(k, angle);
  const double v = angle * angle / 2;  // 1 - cos, to O(angle^4)
  EXPECT_NEAR(R(0, 1), k(0) * k(1) * v - k(2) * angle, 1e-30);
  EXPECT_NEAR(R(1, 2), k(1) * k(2) * v - k(0) * angle, 1e-30);
}

TEST(rotations_axis_angle_matrix, inverse_round_trips_with_angle_in_0_pi) {
  for (int n = 0; n < 1000; ++n) {
    const Vec3<double> k = random_unit_vector();
    const double angle = uniform(0, pi);
    const AxisAngle<double> got = matrix_to_axis_angle(axis_angle_to_matrix(k, angle));
    EXPECT_NEAR(got.angle, angle, 1e-14);
    EXPECT_LT((got.axis - k).norm(), 1e-12);
    // negative angles come back as the positive angle about -axis
    const AxisAngle<double> neg = matrix_to_axis_angle(axis_angle_to_matrix(k, -angle));
    EXPECT_NEAR(neg.angle, angle, 1e-14);
    EXPECT_LT((neg.axis + k).norm(), 1e-12);
  }
}

TEST(rotations_axis_angle_matrix, accurate_near_zero_and_near_pi) {
  for (int n = 0; n < 200; ++n) {
    const Vec3<double> k = random_unit_vector();
    for (double angle : {1e-9, 1e-12, 1e-6}) {
      const AxisAngle<double> got = matrix_to_axis_angle(axis_angle_to_matrix(k, angle));
      EXPECT_NEAR(got.angle, angle, 1e-6 * angle);
      EXPECT_LT((got.axis - k).norm(), 1e-6);
    }
    for (double delta : {1e-9, 1e-7, 1e-12}) {
      // The textbook (R - R^T) / (2 sin) has only ~delta / eps digits left here.
      const AxisAngle<double> got = matrix_to_axis_angle(axis_angle_to_matrix(k, pi - delta));
      EXPECT_NEAR(got.angle, pi - delta, 1e-14);
      EXPECT_LT((got.axis - k).norm(), 1e-12);
    }
    const AxisAngle<double> half_turn = matrix_to_axis_angle(axis_angle_to_matrix(k, pi));
    EXPECT_NEAR(half_turn.angle, pi, 1e-14);
    EXPECT_LT(std::min((half_turn.axis - k).norm(), (half_turn.axis + k).norm()), 1e-14);
  }
}

TEST(rotations_axis_angle_matrix, identity_has_blenders_default_axis) {
  const AxisAngle<double> got = matrix_to_axis_angle(Mat3<double>::Identity());
  EXPECT_EQ(got.angle, 0.0);
  EXPECT_EQ(got.axis, Vec3<double>::UnitY());
}

TEST(rotations_axis_angle_matrix, batches_normalise_broadcast_and_reject) {
  RotationRows<double> axis(1, 3), angles(4, 1), R(4, 9);
  axis << 0, 0, 5;  // not unit: normalised
  angles << 0, pi / 2, pi, -1;
  axis_angle_to_matrix<double>(axis, angles, R);
  for (int n = 0; n < 4; ++n)
    EXPECT_LT(max_abs_difference(matrix_of_row(R, n), elementary_rotation(2, angles(n, 0))), 1e-14);
  RotationRows<double> back_axis(4, 3), back_angle(4, 1);
  matrix_to_axis_angle<double>(R, back_axis, back_angle);
  EXPECT_NEAR(back_angle(3, 0), 1.0, 1e-14);
  EXPECT_LT((back_axis.row(3) - Eigen::RowVector3d(0, 0, -1)).norm(), 1e-14);

  axis << 0, 0, 0;
  EXPECT_THROW(axis_angle_to_matrix<double>(axis, angles, R), invalid_input);
  axis << 1e-200, 0, 0;  // squared length underflows
  EXPECT_THROW(axis_angle_to_matrix<double>(axis, angles, R), invalid_input);
  axis << 1, 0, 0;
  angles(2, 0) = INFINITY;
  EXPECT_THROW(axis_angle_to_matrix<double>(axis, angles, R), invalid_input);
  RotationRows<double> three(3, 1);
  EXPECT_THROW(axis_angle_to_matrix<double>(RotationRows<double>::Ones(2, 3), three, R), invalid_input);
  R.row(1).setZero();
  EXPECT_THROW(matrix_to_axis_angle<double>(R, back_axis, back_angle), invalid_input);
}
