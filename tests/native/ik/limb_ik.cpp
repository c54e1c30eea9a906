#include "marionette/ik/limb_ik.h"

#include <gtest/gtest.h>

#include "ik_testing.h"
#include "marionette/error.h"

using namespace marionette;
using namespace marionette::ik_testing;

namespace {

// A connected limb with straight rest (both bones along the root frame's Y) at a random place.
Chain straight_limb(std::mt19937& gen, double l1, double l2) {
  Chain c = random_chain(gen, 2, Joints::free, 0.0, 0.0);
  c.rest_rotation[0] = random_rotation(gen, pi);
  c.length << l1, l2;
  return c;
}

Eigen::Vector3d random_point(std::mt19937& gen, double r) {
  return Eigen::Vector3d(uniform(gen, -r, r), uniform(gen, -r, r), uniform(gen, -r, r));
}

}  // namespace

TEST(ik_limb_ik, exact_for_reachable_targets_with_law_of_cosines_bend) {
  // The angle between the bones is the law of cosines' pi - acos((l1^2 + l2^2 - d^2) / (2 l1 l2)).
  std::mt19937 gen(1);
  for (int n = 0; n < 2000; ++n) {
    const double l1 = uniform(gen, 0.3, 2), l2 = uniform(gen, 0.3, 2);
    const Chain c = straight_limb(gen, l1, l2);
    const Eigen::Vector3d root = c.rest_offset[0];
    const double d = uniform(gen, std::abs(l1 - l2) + 1e-3, l1 + l2 - 1e-3);
    const Eigen::Vector3d target = root + d * random_point(gen, 1).normalized();
    const auto r = ik::limb_ik<double>(c, target, random_point(gen, 3), Vector(), {});
    const auto P = reference_joints(c, r.angles);
    EXPECT_LT((P.row(2).transpose() - target).norm(), 1e-9) << n;
    EXPECT_LT(r.error, 1e-9);
    EXPECT_TRUE(r.converged);
    const Eigen::Vector3d upper = P.row(1) - P.row(0), lower = P.row(2) - P.row(1);
    const double bend = std::acos(std::clamp(upper.dot(lower) / (l1 * l2), -1.0, 1.0));
    const double interior = std::acos((l1 * l1 + l2 * l2 - d * d) / (2 * l1 * l2));
    EXPECT_NEAR(bend, pi - interior, 1e-7);
    EXPECT_EQ(r.angles(4), 0.0);  // the middle joint only bends about X
    EXPECT_EQ(r.angles(5), 0.0);
  }
}

TEST(ik_limb_ik, pole_sets_the_bend_plane_and_side) {
  std::mt19937 gen(2);
  for (int n = 0; n < 1000; ++n) {
    const Chain c = straight_limb(gen, uniform(gen, 0.5, 1.5), uniform(gen, 0.5, 1.5));
    const Eigen::Vector3d root = c.rest_offset[0];
    const double d = uniform(gen, std::abs(c.length(0) - c.length(1)) + 0.05, c.length.sum() - 0.05);
    const Eigen::Vector3d target = root + d * random_point(gen, 1).normalized();
    const Eigen::Vector3d pole = root + random_point(gen, 3);
    const auto r = ik::limb_ik<double>(c, target, pole, random_angles(gen, c, 1.0), {});
    const Eigen::Vector3d mid = reference_joints(c, r.angles).row(1).transpose();
    const Eigen::Vector3d u = (target - root).normalized();
    const Eigen::Vector3d normal = u.cross(pole - root).normalized();
    EXPECT_LT(std::abs(normal.dot(mid - root)), 1e-9) << n;  // in the plane root-target-pole
    const Eigen::Vector3d off_mid = (mid - root) - u * u.dot(mid - root);
    const Eigen::Vector3d off_pole = (pole - root) - u * u.dot(pole - root);
    EXPECT_GT(off_mid.dot(off_pole), 0.0) << n;  // on the pole's side
  }
}

TEST(ik_limb_ik, pole_angle_turns_the_plane) {
  std::mt19937 gen(3);
  const Chain c = straight_limb(gen, 1.0, 0.8);
  const Eigen::Vector3d root = c.rest_offset[0], target = root + Eigen::Vector3d(0.3, 1.0, 0.6);
  const Eigen::Vector3d pole = root + Eigen::Vector3d(2, 0, 0);
  const Eigen::Vector3d u = (target - root).normalized();
  auto offset = [&](double angle) {
    ik::LimbOptions<double> o;
    o.pole_angle = angle;
    const auto r = ik::limb_ik<double>(c, target, pole, Vector(), o);
    EXPECT_LT(r.error, 1e-9);
    const Eigen::Vector3d m = reference_joints(c, r.angles).row(1).transpose() - root;
    return Eigen::Vector3d((m - u * u.dot(m)).normalized());
  };
  const Eigen::Vector3d a = offset(0), b = offset(0.7);
  EXPECT_NEAR(std::atan2(u.dot(a.cross(b)), a.dot(b)), 0.7, 1e-9);
}

TEST(ik_limb_ik, out_of_reach_straightens_and_too_near_folds) {
  std::mt19937 gen(4);
  for (int n = 0; n < 500; ++n) {
    const double l1 = uniform(gen, 0.5, 1.5), l2 = n % 3 == 0 ? l1 : uniform(gen, 0.5, 1.5);
    const Chain c = straight_limb(gen, l1, l2);
    const Eigen::Vector3d root = c.rest_offset[0], dir = random_point(gen, 1).normalized();
    auto far = ik::limb_ik<double>(c, root + (l1 + l2) * uniform(gen, 1.0, 5.0) * dir, random_point(gen, 3),
                                   Vector(), {});
    ASSERT_TRUE(far.angles.allFinite());
    auto P = reference_joints(c, far.angles);
    EXPECT_LT((P.row(2).transpose() - (root + (l1 + l2) * dir)).norm(), 1e-9);
    // At exactly |l1 - l2| (0 for equal bones: the target at the root) the limb folds.
    const double d = std::abs(l1 - l2) * uniform(gen, 0.0, 1.0);
    const auto near = ik::limb_ik<double>(c, root + d * dir, random_point(gen, 3), Vector(), {});
    ASSERT_TRUE(near.angles.allFinite()) << n;
    P = reference_joints(c, near.angles);
    EXPECT_NEAR((P.row(2) - P.row(0)).norm(), std::abs(l1 - l2), 1e-9);
    if (l1 == l2) EXPECT_LT(near.error, 1e-9 + d);
  }
}

TEST(ik_limb_ik, target_at_root_and_pole_on_the_line_are_deterministic) {
  std::mt19937 gen(5);
  const Chain c = straight_limb(gen, 1.0, 1.0);
  const Eigen::Vector3d root = c.rest_offset[0];
  const Vector start = random_angles(gen, c, 1.0);
  const auto a = ik::limb_ik<double>(c, root, std::nullopt, start, {});
  const auto b = ik::limb_ik<double>(c, root, root, start, {});
  ASSERT_TRUE(a.angles.allFinite() && b.angles.allFinite());
  EXPECT_EQ(a.angles, ik::limb_ik<double>(c, root, std::nullopt, start, {}).angles);
  EXPECT_LT(a.error, 1e-12);
  EXPECT_LT(b.error, 1e-12);
  const Eigen::Vector3d target = root + Eigen::Vector3d(0.2, 1.1, -0.4);
  const auto on_line = ik::limb_ik<double>(c, target, root + 3 * (target - root), start, {});
  ASSERT_TRUE(on_line.angles.allFinite());
  EXPECT_LT(on_line.error, 1e-9);
}

TEST(ik_limb_ik, general_rest_offsets_and_z_bend) {
  // A non-connected, bent rest limb bending about Z: still exact where reachable.
  std::mt19937 gen(6);
  int exact = 0;
  for (int n = 0; n < 1000; ++n) {
    Chain c = random_chain(gen, 2, Joints::free, 0.5, 0.3);
    ik::LimbOptions<double> o;
    o.bend_axis = n % 2 ? 2 : 0;
    Vector truth = Vector::Zero(6);
    truth.head<3>() = random_angles(gen, c, 2.0).head<3>();
    truth(3 + o.bend_axis) = uniform(gen, -2.5, 2.5);
    const Eigen::Vector3d target = reference_end(c, truth);  // reachable with that hinge
    const auto r = ik::limb_ik<double>(c, target, random_point(gen, 3), Vector(), o);
    exact += r.error < 1e-9;
  }
  EXPECT_EQ(exact, 1000);
}

TEST(ik_limb_ik, locks_and_limits_apply_after) {
  std::mt19937 gen(7);
  Chain c = straight_limb(gen, 1, 1);
  c.limited(3) = true;
  c.min(3) = -0.2;
  c.max(3) = 0.2;
  c.locked(1) = true;
  Vector start = Vector::Zero(6);
  start(1) = 0.4;
  const auto r = ik::limb_ik<double>(c, c.rest_offset[0] + Eigen::Vector3d(0.5, 0.5, 0), std::nullopt, start, {});
  EXPECT_TRUE(within_limits(c, r.angles, start, 0.0));
  EXPECT_NEAR(r.error, (reference_end(c, r.angles) - (c.rest_offset[0] + Eigen::Vector3d(0.5, 0.5, 0))).norm(), 1e-12);
}

TEST(ik_limb_ik, bad_input_throws) {
  std::mt19937 gen(8);
  const Chain c = straight_limb(gen, 1, 1), three = random_chain(gen, 3, Joints::free);
  const Eigen::Vector3d t(0.5, 0.5, 0.5);
  EXPECT_THROW(ik::limb_ik<double>(three, t, std::nullopt, Vector(), {}), invalid_input);
  EXPECT_THROW(ik::limb_ik<double>(c, Eigen::Vector3d(std::nan(""), 0, 0), std::nullopt, Vector(), {}),
               invalid_input);
  EXPECT_THROW(ik::limb_ik<double>(c, t, Eigen::Vector3d(INFINITY, 0, 0), Vector(), {}), invalid_input);
  ik::LimbOptions<double> o;
  o.bend_axis = 1;
  EXPECT_THROW(ik::limb_ik<double>(c, t, std::nullopt, Vector(), o), invalid_input);
  Chain zero = c;
  zero.rest_offset[1] = Eigen::Vector3d(0, -1, 0);  // the middle joint on the root
  EXPECT_THROW(ik::limb_ik<double>(zero, t, std::nullopt, Vector(), {}), invalid_input);
}
