#include "marionette/ik/joint_rotation.h"

#include <gtest/gtest.h>

#include "ik_testing.h"
#include "marionette/error.h"

using namespace marionette;
using namespace marionette::ik_testing;

namespace {

Eigen::Matrix3d product(const Eigen::Vector3d& a) {
  return (Eigen::AngleAxisd(a(0), Eigen::Vector3d::UnitX()) * Eigen::AngleAxisd(a(2), Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(a(1), Eigen::Vector3d::UnitY()))
      .toRotationMatrix();
}

Eigen::Vector3d random_triple(std::mt19937& gen, double spread) {
  return Eigen::Vector3d(uniform(gen, -spread, spread), uniform(gen, -spread, spread), uniform(gen, -spread, spread));
}

}  // namespace

TEST(ik_joint_rotation, is_rx_rz_ry) {
  std::mt19937 gen(1);
  for (int n = 0; n < 2000; ++n) {
    const Eigen::Vector3d a = random_triple(gen, 4.0);
    EXPECT_LT((ik::joint_rotation(a) - product(a)).norm(), 1e-14);
  }
}

TEST(ik_joint_rotation, twist_does_not_move_the_bone_axis) {
  // Y applies first, so the bone direction R e_y depends on x and z only.
  std::mt19937 gen(2);
  for (int n = 0; n < 200; ++n) {
    Eigen::Vector3d a = random_triple(gen, 3.0), b = a;
    b(1) = uniform(gen, -3, 3);
    EXPECT_LT((ik::joint_rotation(a).col(1) - ik::joint_rotation(b).col(1)).norm(), 1e-14);
  }
}

TEST(ik_joint_rotation, quaternion_matches_matrix) {
  std::mt19937 gen(3);
  for (int n = 0; n < 2000; ++n) {
    const Eigen::Vector3d a = random_triple(gen, 4.0);
    const Quat<double> q = ik::joint_quaternion(a);
    EXPECT_NEAR(q.norm(), 1.0, 1e-15);
    const Eigen::Matrix3d R = Eigen::Quaterniond(q(0), q(1), q(2), q(3)).toRotationMatrix();
    EXPECT_LT((R - product(a)).norm(), 1e-14);
  }
}

TEST(ik_joint_rotation, batch_quaternions) {
  std::mt19937 gen(4);
  Vector angles(15);
  for (int k = 0; k < 15; ++k) angles(k) = uniform(gen, -3, 3);
  Eigen::Matrix<double, Eigen::Dynamic, 4, Eigen::RowMajor> Q(5, 4);
  ik::joint_quaternions<double>(angles, Q);
  for (int i = 0; i < 5; ++i) {
    const Eigen::Matrix3d R = Eigen::Quaterniond(Q(i, 0), Q(i, 1), Q(i, 2), Q(i, 3)).toRotationMatrix();
    EXPECT_LT((R - product(angles.segment<3>(3 * i))).norm(), 1e-14);
  }
  Eigen::Matrix<double, Eigen::Dynamic, 4, Eigen::RowMajor> wrong(4, 4);
  EXPECT_THROW(ik::joint_quaternions<double>(angles, wrong), invalid_input);
}

TEST(ik_joint_rotation, angles_round_trip_near_previous) {
  // joint_angles(R, previous) reproduces R and returns the angles themselves when
  // previous is near them (continuity), including 2 pi away and close to gimbal lock.
  std::mt19937 gen(5);
  for (int n = 0; n < 2000; ++n) {
    Eigen::Vector3d a = random_triple(gen, 1.4);
    if (n % 4 == 0) a(2) = (n % 8 ? 1 : -1) * (pi / 2 - uniform(gen, 1e-6, 1e-2));
    if (n % 5 == 0) a(0) += 2 * pi;
    const Eigen::Vector3d previous = a + random_triple(gen, 1e-3);
    const Eigen::Vector3d b = ik::joint_angles(product(a), previous);
    EXPECT_LT((product(b) - product(a)).norm(), 1e-9);
    EXPECT_LT((b - a).norm(), 1e-6) << a.transpose() << " -> " << b.transpose();
  }
}

// More joints than one block of the batch sine/cosine (32), angles of every size.
TEST(ik_joint_rotation, batch_quaternions_many_joints) {
  std::mt19937 gen(5);
  const int joints = 77;
  Vector angles(3 * joints);
  for (int k = 0; k < 3 * joints; ++k) angles(k) = k % 4 == 0 ? uniform(gen, -1e3, 1e3) : uniform(gen, -7, 7);
  angles(5) = 3e6;  // beyond the reduction's range
  Eigen::Matrix<double, Eigen::Dynamic, 4, Eigen::RowMajor> Q(joints, 4);
  ik::joint_quaternions<double>(angles, Q);
  for (int i = 0; i < joints; ++i) {
    const double x = angles(3 * i) / 2, y = angles(3 * i + 1) / 2, z = angles(3 * i + 2) / 2;
    // qx qz qy by Eigen's own product.
    const Eigen::Quaterniond q = Eigen::Quaterniond(std::cos(x), std::sin(x), 0, 0) *
                                 Eigen::Quaterniond(std::cos(z), 0, 0, std::sin(z)) *
                                 Eigen::Quaterniond(std::cos(y), 0, std::sin(y), 0);
    EXPECT_LT((Q.row(i).transpose() - Eigen::Vector4d(q.w(), q.x(), q.y(), q.z())).cwiseAbs().maxCoeff(), 1e-13) << i;
  }
}
