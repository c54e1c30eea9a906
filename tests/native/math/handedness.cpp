#include "marionette/math/handedness.h"

#include <gtest/gtest.h>

#include "marionette/error.h"
#include "marionette/math/euler_matrix.h"
#include "marionette/math/quat_matrix.h"
#include "rotation_testing.h"

using namespace marionette;
using namespace marionette::rotation_testing;

namespace {
const Mat3<double> mirror = Eigen::Vector3d(1, 1, -1).asDiagonal();
}

TEST(rotations_handedness, matrix_is_mirror_r_mirror) {
  for (int n = 0; n < 200; ++n) {
    const Mat3<double> R = random_rotation();
    const Mat3<double> L = flip_handedness_matrix(R);
    EXPECT_LT(max_abs_difference(L, Mat3<double>(mirror * R * mirror)), 1e-16);
    EXPECT_NEAR(L.determinant(), 1.0, 1e-14) << "still a rotation";
    EXPECT_EQ(flip_handedness_matrix(L), R) << "its own inverse";
  }
}

TEST(rotations_handedness, transforms_rotation_and_translation_together) {
  for (int n = 0; n < 200; ++n) {
    Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
    T.topLeftCorner<3, 3>() = random_rotation();
    T.topRightCorner<3, 1>() = Vec3<double>(uniform(-3, 3), uniform(-3, 3), uniform(-3, 3));
    const Eigen::Matrix4d L = flip_handedness_matrix(T);
    EXPECT_EQ(Mat3<double>(L.topLeftCorner<3, 3>()), flip_handedness_matrix(Mat3<double>(T.topLeftCorner<3, 3>())));
    EXPECT_EQ(Vec3<double>(L.topRightCorner<3, 1>()), flip_handedness_vector(Vec3<double>(T.topRightCorner<3, 1>())));
    // The same point in both frames: L (M p) = M (T p).
    const Eigen::Vector4d p(uniform(-1, 1), uniform(-1, 1), uniform(-1, 1), 1);
    const Eigen::Vector4d Mp(p(0), p(1), -p(2), 1), TP = T * p;
    EXPECT_LT((L * Mp - Eigen::Vector4d(TP(0), TP(1), -TP(2), 1)).norm(), 1e-14);
  }
}

TEST(rotations_handedness, euler_negates_x_and_y_in_every_order) {
  for (EulerOrder order : all_orders())
    for (int n = 0; n < 200; ++n) {
      const Vec3<double> e(uniform(-pi, pi), uniform(-pi, pi), uniform(-pi, pi));
      const Vec3<double> f = flip_handedness_euler(e);
      EXPECT_EQ(f, Vec3<double>(-e(0), -e(1), e(2)));
      EXPECT_LT(max_abs_difference(euler_to_matrix(f, order), Mat3<double>(mirror * euler_to_matrix(e, order) * mirror)),
                1e-14);
    }
}

TEST(rotations_handedness, quaternion_is_that_of_the_mirrored_matrix) {
  for (int n = 0; n < 200; ++n) {
    const Quat<double> q = random_unit_quat();
    EXPECT_LT(max_abs_difference(quat_to_matrix(flip_handedness_quat(q)), Mat3<double>(mirror * quat_to_matrix(q) * mirror)),
              1e-14);
  }
}

TEST(rotations_handedness, batches) {
  RotationRows<double> R(2, 9), out9(2, 9), T = RotationRows<double>::Zero(1, 16), out16(1, 16);
  R.row(0) = matrix_rows<double>({random_rotation()}).row(0);
  R.row(1) = matrix_rows<double>({random_rotation()}).row(0);
  flip_handedness_matrix<double>(R, out9);
  EXPECT_EQ(matrix_of_row(out9, 1), flip_handedness_matrix(matrix_of_row(R, 1)));
  T(0, 11) = 2;  // T(2, 3): the z translation
  flip_handedness_matrix<double>(T, out16);
  EXPECT_EQ(out16(0, 11), -2);
  RotationRows<double> e(1, 3), f(1, 3), q(1, 4), g(1, 4);
  e << 1, 2, 3;
  flip_handedness_euler<double>(e, f);
  EXPECT_EQ(f, (RotationRows<double>(1, 3) << -1, -2, 3).finished());
  flip_handedness_vector<double>(e, f);
  EXPECT_EQ(f, (RotationRows<double>(1, 3) << 1, 2, -3).finished());
  q << 1, 2, 3, 4;
  flip_handedness_quat<double>(q, g);
  EXPECT_EQ(g, (RotationRows<double>(1, 4) << 1, -2, -3, 4).finished());
  e(0, 1) = std::nan("");
  EXPECT_THROW(flip_handedness_euler<double>(e, f), invalid_input);
  EXPECT_THROW(flip_handedness_matrix<double>(R, out16), invalid_input);
}
