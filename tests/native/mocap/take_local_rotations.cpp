#include "marionette/mocap/take_local_rotations.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "marionette/error.h"
#include "take_testing.h"

using namespace marionette;
using namespace marionette::take_testing;
using c = channel;

namespace {
take::Rows4d rotations(const take& t) {
  take::Rows4d Q(t.motion.rows() * Eigen::Index(t.names.size()), 4);
  take_local_rotations(t, Q);
  return Q;
}
const double pi = 3.14159265358979323846;
Eigen::Matrix3d axis_matrix(int axis, double degrees) {
  return Eigen::AngleAxisd(degrees * pi / 180, Eigen::Vector3d::Unit(axis)).toRotationMatrix();
}
}  // namespace

TEST(mocap_take_local_rotations, one_joint_90_degrees_about_z) {
  take t = make_take({-1}, {{c::x_position, c::y_position, c::z_position, c::z_rotation}});
  t.motion.row(0) << 5, 6, 7, 90;
  const auto Q = rotations(t);
  EXPECT_LT((Q.row(0) - Eigen::RowVector4d(std::sqrt(0.5), 0, 0, std::sqrt(0.5))).norm(), 1e-15);
}

TEST(mocap_take_local_rotations, matches_the_matrix_product_of_the_channels) {
  std::mt19937 gen(5);
  for (int n = 0; n < 10; ++n) {
    const take t = random_take(gen, 8, 50, n % 2 == 1);
    const auto Q = rotations(t);
    for (int f = 0; f < 50; ++f)
      for (int j = 0; j < 8; ++j) {
        Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
        for (std::size_t k = 0; k < t.channels[j].size(); ++k) {
          const int ch = int(t.channels[j][k]);
          if (ch >= 3) R = R * axis_matrix(ch - 3, t.motion(f, t.channel_start[j] + int(k)));
        }
        const Eigen::Matrix3d C =
            Eigen::Quaterniond(t.axes(j, 0), t.axes(j, 1), t.axes(j, 2), t.axes(j, 3)).toRotationMatrix();
        R = C * R * C.transpose();
        const Eigen::RowVector4d q = Q.row(f * 8 + j);
        EXPECT_NEAR(q.norm(), 1, 1e-14);
        const Eigen::Matrix3d Rq = Eigen::Quaterniond(q(0), q(1), q(2), q(3)).toRotationMatrix();
        EXPECT_LT((Rq - R).norm(), 1e-13) << n << " " << f << " " << j;
      }
  }
}

TEST(mocap_take_local_rotations, a_smooth_track_gives_a_continuous_quaternion_track) {
  // Two full turns about Z, 3 degrees a frame: consecutive quaternions stay close (no sign flips).
  take t = make_take({-1}, {{c::z_rotation, c::x_rotation}}, 241);
  for (int f = 0; f < 241; ++f) t.motion.row(f) << 3.0 * f, 20;
  const auto Q = rotations(t);
  for (int f = 1; f < 241; ++f) EXPECT_GT(Q.row(f).dot(Q.row(f - 1)), std::cos(3.0 * pi / 180)) << f;
  EXPECT_NEAR(Q(240, 0), Q(0, 0), 1e-12);  // 720 degrees: back to the same sign
}

TEST(mocap_take_local_rotations, bad_output_size_throws) {
  const take t = make_take({-1}, {{c::z_rotation}}, 3);
  take::Rows4d Q(2, 4);
  EXPECT_THROW(take_local_rotations(t, Q), invalid_input);
}
