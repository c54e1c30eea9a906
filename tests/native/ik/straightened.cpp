#include "marionette/ik/straightened.h"

#include <gtest/gtest.h>

#include "ik_testing.h"
#include "marionette/error.h"
#include "marionette/ik/chain.h"

using namespace marionette;
using namespace marionette::ik_testing;

namespace {

// Unit direction from a to b.
Eigen::Vector3d towards(const Eigen::Vector3d& a, const Eigen::Vector3d& b) { return (b - a).normalized(); }

// The tail of bone i: the end effector of the chain cut after it (with rest offsets the
// next bone's head is elsewhere).
Eigen::Vector3d tail_of(const Chain& c, const Vector& angles, Eigen::Index i) {
  Chain cut = c;
  cut.rest_rotation.resize(i + 1);
  cut.rest_offset.resize(i + 1);
  cut.length = c.length.head(i + 1);
  return reference_end(cut, angles.head(3 * (i + 1)));
}

}  // namespace

// Every bone points from its head at the target (checked on the AngleAxis reference FK),
// without twist; with rest offsets between the bones, and targets anywhere.
TEST(ik_straightened, every_bone_points_at_the_target) {
  std::mt19937 gen(1);
  for (int n = 0; n < 300; ++n) {
    const Chain c = random_chain(gen, 1 + n % 15, Joints::free, 1.0, n % 2 ? 0.4 : 0.0);
    const Eigen::Vector3d target(uniform(gen, -30, 30), uniform(gen, -30, 30), uniform(gen, -30, 30));
    const Vector angles = ik::straightened<double>(c, target);
    const auto P = reference_joints(c, angles);
    for (Eigen::Index i = 0; i < c.bones(); ++i) {
      const Eigen::Vector3d head = P.row(i).transpose(), tail = tail_of(c, angles, i);
      EXPECT_GT(towards(head, tail).dot(towards(head, target)), 1 - 1e-12) << n << " bone " << i;
      EXPECT_EQ(angles(3 * i + 1), 0.0);
    }
  }
}

// Connected and out of reach: the whole chain on the root-target line, the tip at the
// chain's length from the root.
TEST(ik_straightened, connected_chain_lies_on_the_root_target_line) {
  std::mt19937 gen(2);
  for (int n = 0; n < 200; ++n) {
    const Chain c = random_chain(gen, 2 + n % 30, Joints::free, 1.0, 0.0);
    const Eigen::Vector3d root = c.rest_offset[0];
    const Eigen::Vector3d u = Eigen::Vector3d(uniform(gen, -1, 1), uniform(gen, -1, 1), uniform(gen, -1, 1)).normalized();
    const Eigen::Vector3d target = root + u * ik::reach(c) * uniform(gen, 1.01, 3);
    const auto P = reference_joints(c, ik::straightened<double>(c, target));
    for (Eigen::Index i = 0; i <= c.bones(); ++i) {
      const Eigen::Vector3d d = P.row(i).transpose() - root;
      EXPECT_LT((d - u * u.dot(d)).norm(), 1e-12 * ik::reach(c)) << n;
    }
    EXPECT_NEAR(u.dot(P.row(c.bones()).transpose() - root), ik::reach(c), 1e-12 * ik::reach(c));
  }
}

TEST(ik_straightened, locked_dofs_stay_at_rest_and_a_target_on_a_head_leaves_the_bone) {
  std::mt19937 gen(3);
  Chain c = random_chain(gen, 4, Joints::free, 0.5, 0.0);
  c.locked(0) = c.locked(5) = true;
  const Vector angles = ik::straightened<double>(c, Eigen::Vector3d(5, -3, 2));
  EXPECT_EQ(angles(0), 0.0);
  EXPECT_EQ(angles(5), 0.0);
  EXPECT_NE(angles(2), 0.0);
  // The root's head itself: bone 0 keeps its rest pose (no direction to turn to).
  const Vector at_root = ik::straightened<double>(c, c.rest_offset[0]);
  EXPECT_EQ(at_root.head<3>().cwiseAbs().maxCoeff(), 0.0);
  EXPECT_TRUE(at_root.allFinite());
}

TEST(ik_straightened, bad_input_throws) {
  std::mt19937 gen(4);
  Chain c = random_chain(gen, 3, Joints::free);
  EXPECT_THROW(ik::straightened<double>(c, Eigen::Vector3d(std::nan(""), 0, 0)), invalid_input);
  c.length(1) = -1;
  EXPECT_THROW(ik::straightened<double>(c, Eigen::Vector3d(1, 0, 0)), invalid_input);
}
