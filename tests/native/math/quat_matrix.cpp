#include "marionette/math/quat_matrix.h"

#include <gtest/gtest.h>

#include "marionette/error.h"
#include "marionette/math/axis_angle_matrix.h"
#include "marionette/math/rotation_batch.h"
#include "rotation_testing.h"

using namespace marionette;
using namespace marionette::rotation_testing;

namespace {

Eigen::Quaterniond eigen_quat(const Quat<double>& q) { return Eigen::Quaterniond(q(0), q(1), q(2), q(3)); }

// Rotations that send matrix_to_quat down each of its four branches, near and at pi.
std::vector<Mat3<double>> branch_rotations() {
  std::vector<Mat3<double>> out;
  for (int axis = 0; axis < 3; ++axis)
    for (double angle : {0.0, 1e-9, 0.5, 2.0, 3.0, pi - 1e-6, pi - 1e-9, pi, -pi + 1e-9})
      for (int n = 0; n < 5; ++n) {
        // mostly about one coordinate axis, tilted a little at random
        Vec3<double> k = Vec3<double>::Unit(axis) + 0.2 * random_unit_vector();
        out.push_back(Eigen::AngleAxisd(angle, k.normalized()).toRotationMatrix());
      }
  return out;
}

}  // namespace

TEST(rotations_quat_matrix, matches_eigen_and_the_course_notes_formula) {
  for (int n = 0; n < 1000; ++n) {
    const Quat<double> q = random_unit_quat();
    const Mat3<double> R = quat_to_matrix(q);
    EXPECT_LT(max_abs_difference(R, eigen_quat(q).toRotationMatrix()), 1e-14);
    EXPECT_LT(max_abs_difference(R, quat_to_matrix(Quat<double>(-q))), 1e-14) << "q and -q are one rotation";
    EXPECT_LT(max_abs_difference(R * R.transpose(), Mat3<double>::Identity()), 1e-14);
    EXPECT_NEAR(R.determinant(), 1.0, 1e-14);
  }
}

TEST(rotations_quat_matrix, closed_form_quarter_turn) {
  // 90 degrees about z: (cos 45, 0, 0, sin 45) sends x to y.
  const Quat<double> q(std::sqrt(0.5), 0, 0, std::sqrt(0.5));
  EXPECT_LT((quat_to_matrix(q) * Vec3<double>::UnitX() - Vec3<double>::UnitY()).norm(), 1e-14);
}

TEST(rotations_quat_matrix, round_trips_through_every_branch) {
  std::vector<Mat3<double>> rotations = branch_rotations();
  for (int n = 0; n < 500; ++n) rotations.push_back(random_rotation());
  for (const Mat3<double>& R : rotations) {
    const Quat<double> q = matrix_to_quat(R);
    EXPECT_GE(q(0), 0.0);
    EXPECT_NEAR(q.norm(), 1.0, 1e-14);
    EXPECT_LT(max_abs_difference(quat_to_matrix(q), R), 2e-15);
    // the same rotation as Eigen's quaternion of R, up to sign
    const Eigen::Quaterniond e(R);
    EXPECT_NEAR(std::abs(eigen_quat(q).dot(e)), 1.0, 1e-14);
  }
}

TEST(rotations_quat_matrix, float32_round_trips) {
  for (int n = 0; n < 1000; ++n) {
    const Mat3<float> R = random_rotation<float>();
    EXPECT_LT(max_abs_difference(quat_to_matrix(matrix_to_quat(R)), R), 1e-6f);
  }
}

TEST(rotations_quat_matrix, normalises_a_nearly_orthonormal_matrix) {
  const Mat3<double> R = random_rotation() * (1 + 2e-6);
  EXPECT_NEAR(matrix_to_quat(R).norm(), 1.0, 1e-14);
}

TEST(rotations_quat_matrix, batches_match_and_reject_bad_input) {
  const int count = int(rotation_parallel_threshold) + 5000;  // runs in parallel
  RotationRows<double> q(count, 4);
  for (int n = 0; n < count; ++n) q.row(n) = random_unit_quat().transpose();
  RotationRows<double> R(count, 9), back(count, 4);
  quat_to_matrix<double>(q, R);
  matrix_to_quat<double>(R, back);
  for (int n = 0; n < count; n += 101) {
    EXPECT_EQ(matrix_of_row(R, n), quat_to_matrix(Quat<double>(q.row(n).transpose())));
    EXPECT_NEAR(std::abs(back.row(n).dot(q.row(n))), 1.0, 1e-14);
  }
  q.row(count - 9) *= 1 + 5e-6;  // within the float64 tolerance of 1e-5
  EXPECT_NO_THROW(quat_to_matrix<double>(q, R));
  q.row(count - 8) *= 1 + 2e-5;
  EXPECT_THROW(quat_to_matrix<double>(q, R), invalid_input);
  q.row(count - 8).normalize();
  q(3, 0) = std::nan("");
  EXPECT_THROW(quat_to_matrix<double>(q, R), invalid_input);

  RotationRows<float> Rf = R.cast<float>(), qf(count, 4);
  Rf.row(9).head<3>() *= 1 + 5e-5f;  // within the float32 tolerance of 1e-4
  EXPECT_NO_THROW(matrix_to_quat<float>(Rf, qf));
  Rf.row(9).head<3>() *= -1;  // a reflection
  EXPECT_THROW(matrix_to_quat<float>(Rf, qf), invalid_input);
  RotationRows<float> wrong(count, 3);
  EXPECT_THROW(matrix_to_quat<float>(Rf, wrong), invalid_input);
}
