#include "marionette/mocap/take_world_positions.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "marionette/error.h"
#include "take_testing.h"

using namespace marionette;
using namespace marionette::take_testing;
using c = channel;

namespace {
take::Rows3d positions(const take& t) {
  take::Rows3d P(t.motion.rows() * Eigen::Index(t.names.size()), 3);
  take_world_positions(t, P);
  return P;
}
const double pi = 3.14159265358979323846;
}  // namespace

TEST(mocap_take_world_positions, one_joint_turned_90_degrees_moves_its_child) {
  take t = make_take({-1, 0}, {{c::x_position, c::y_position, c::z_position, c::z_rotation}, {}}, 2);
  t.offsets.row(1) << 1, 0, 0;
  t.offsets.row(0) << 7, 7, 7;  // ignored: the root has position channels
  t.motion.row(0) << 2, 3, 4, 90;
  t.motion.row(1) << 0, 0, 0, -90;
  const auto P = positions(t);
  EXPECT_LT((at(P, 2, 0, 0) - Eigen::Vector3d(2, 3, 4)).norm(), 1e-15);
  EXPECT_LT((at(P, 2, 0, 1) - Eigen::Vector3d(2, 4, 4)).norm(), 1e-15);
  EXPECT_LT((at(P, 2, 1, 1) - Eigen::Vector3d(0, -1, 0)).norm(), 1e-15);
}

TEST(mocap_take_world_positions, channels_multiply_in_file_order) {
  // Zrotation Xrotation (R = Rz Rx) takes (0,1,0) to (0,0,1); Xrotation Zrotation to (-1,0,0).
  for (bool zx : {true, false}) {
    take t = make_take({-1, 0}, {zx ? std::vector<channel>{c::z_rotation, c::x_rotation}
                                     : std::vector<channel>{c::x_rotation, c::z_rotation},
                                 {}});
    t.offsets.row(1) << 0, 1, 0;
    t.motion.row(0) << 90, 90;
    const Eigen::Vector3d expected = zx ? Eigen::Vector3d(0, 0, 1) : Eigen::Vector3d(-1, 0, 0);
    EXPECT_LT((at(positions(t), 2, 0, 1) - expected).norm(), 1e-15) << zx;
  }
}

TEST(mocap_take_world_positions, two_joint_chain_known_positions) {
  // root (0,0,0) -> elbow at (0,1,0) bent 90 about X -> hand at (0,1,1); the root's
  // Y turn of 90 then takes the chain to elbow (0,1,0), hand (1,1,0).
  take t = make_take({-1, 0, 1}, {{c::y_rotation}, {c::x_rotation}, {}}, 2);
  t.offsets.row(1) << 0, 1, 0;
  t.offsets.row(2) << 0, 1, 0;
  t.motion.row(0) << 0, 90;
  t.motion.row(1) << 90, 90;
  const auto P = positions(t);
  EXPECT_LT((at(P, 3, 0, 2) - Eigen::Vector3d(0, 1, 1)).norm(), 1e-15);
  EXPECT_LT((at(P, 3, 1, 1) - Eigen::Vector3d(0, 1, 0)).norm(), 1e-15);
  EXPECT_LT((at(P, 3, 1, 2) - Eigen::Vector3d(1, 1, 0)).norm(), 1e-15);
}

TEST(mocap_take_world_positions, axis_conjugates_the_channel_rotation) {
  // C = 90 about Y takes X to -Z: Xrotation 90 inside it turns (0,1,0) about -Z to (1,0,0).
  take t = make_take({-1, 0}, {{c::x_rotation}, {}});
  t.offsets.row(1) << 0, 1, 0;
  t.axes.row(0) << std::cos(pi / 4), 0, std::sin(pi / 4), 0;
  t.motion.row(0) << 90;
  EXPECT_LT((at(positions(t), 2, 0, 1) - Eigen::Vector3d(1, 0, 0)).norm(), 1e-15);
}

TEST(mocap_take_world_positions, partial_position_channels_read_zero_for_missing_axes) {
  take t = make_take({-1, 0}, {{}, {c::y_position}});
  t.offsets.row(0) << 1, 2, 3;
  t.offsets.row(1) << 5, 5, 5;
  t.motion.row(0) << 4;
  EXPECT_LT((at(positions(t), 2, 0, 1) - Eigen::Vector3d(1, 6, 3)).norm(), 1e-15);
}

TEST(mocap_take_world_positions, bone_lengths_kept_and_roots_independent_on_random_takes) {
  std::mt19937 gen(3);
  for (int n = 0; n < 20; ++n) {
    const take t = random_take(gen, 12, 300, n % 2 == 1);
    const int J = 12;
    const auto P = positions(t);
    for (int f = 0; f < 300; f += 7)
      for (int j = 0; j < J; ++j) {
        if (t.parents[j] < 0) {
          // A root sits at its position channels.
          EXPECT_LT((at(P, J, f, j) - t.motion.row(f).segment<3>(t.channel_start[j]).transpose()).norm(), 1e-12);
        } else {
          EXPECT_NEAR((at(P, J, f, j) - at(P, J, f, t.parents[j])).norm(), t.offsets.row(j).norm(), 1e-12);
        }
      }
  }
}

TEST(mocap_take_world_positions, bad_takes_and_outputs_throw) {
  take t = make_take({-1, 0}, {{c::x_rotation}, {}});
  take::Rows3d P(3, 3);
  EXPECT_THROW(take_world_positions(t, P), invalid_input);  // 1 frame * 2 joints rows
  t.motion.resize(1, 2);
  take::Rows3d Q(2, 3);
  EXPECT_THROW(take_world_positions(t, Q), invalid_input);  // 2 columns for 1 channel
  t.motion = take::Motion::Constant(1, 1, std::nan(""));
  EXPECT_THROW(take_world_positions(t, Q), invalid_input);
  t.motion.setZero();
  t.parents = {1, -1};
  EXPECT_THROW(take_world_positions(t, Q), invalid_input);  // child before parent
}
