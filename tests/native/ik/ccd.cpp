#include "marionette/ik/ccd.h"

#include <gtest/gtest.h>

#include "ik_testing.h"
#include "marionette/error.h"
#include "marionette/ik/joint_rotation.h"

using namespace marionette;
using namespace marionette::ik_testing;

namespace {

SweepStats run_sweep(int bones, Joints joints, int cases, bool bent, bool ball, int seed, int iterations) {
  std::mt19937 gen(seed);
  const Chain c = random_chain(gen, bones, joints);
  ik::CcdOptions<double> o;
  o.max_iterations = iterations;
  o.ball_joints = ball;
  return sweep(gen, c, cases, bent, std::string("ccd ") + (ball ? "ball" : "hinge") +
                                        joint_kind(joints),
               [&](const Eigen::Vector3d& target, const Vector& start, double tolerance) {
                 o.tolerance = tolerance;
                 return ik::ccd<double>(c, target, start, o);
               });
}

}  // namespace

// 1000 reachable targets per chain and start; the tolerance is 1e-4 of the reach.
TEST(ik_ccd, converges_on_random_reachable_targets) {
  for (int bones : {3, 10})
    for (Joints joints : {Joints::free, Joints::limited})
      for (bool bent : {false, true}) {
        if (bones == 3 && joints == Joints::limited) continue;  // see below
        const SweepStats s = run_sweep(bones, joints, 1000, bent, true, 10 * bones + bent, 1000);
        EXPECT_GE(s.rate(), 0.99) << bones << " bones";
        EXPECT_TRUE(s.limits_ok);
      }
}

// Limits make the reachable set non-convex: a descent method, CCD or Jacobian, can stop
// in a local minimum against a limit. Short chains, with little redundancy to go around,
// and one-sided hinges (knees) do so most (5-13% of targets for 3 bones); these record
// the rates with a looser bound.
TEST(ik_ccd, short_or_hinged_limited_chains) {
  for (auto [bones, joints] : {std::pair{3, Joints::limited}, {3, Joints::mixed}, {10, Joints::mixed}})
    for (bool bent : {false, true}) {
      const SweepStats s = run_sweep(bones, joints, 1000, bent, true, 10 * bones + bent, 1000);
      EXPECT_GE(s.rate(), 0.85) << bones << " bones";
      EXPECT_TRUE(s.limits_ok);
    }
}

TEST(ik_ccd, converges_on_long_chains) {
  // 50 joints: 200 targets per start keep the suite fast (the 3 and 10 joint sweeps do 1000).
  for (Joints joints : {Joints::free, Joints::limited, Joints::mixed})
    for (bool bent : {false, true}) {
      const SweepStats s = run_sweep(50, joints, 200, bent, true, 500 + bent, 1000);
      EXPECT_GE(s.rate(), 0.99);
      EXPECT_TRUE(s.limits_ok);
    }
}

TEST(ik_ccd, hinge_steps_alone_converge) {
  for (bool bent : {false, true}) {
    const SweepStats s = run_sweep(10, Joints::free, 300, bent, false, 77 + bent, 1000);
    EXPECT_GE(s.rate(), 0.99);
  }
}

TEST(ik_ccd, locked_axes_never_move_and_limits_hold) {
  // Locked DOFs start away from 0 (and outside their unused limits): they must stay exactly there.
  std::mt19937 gen(5);
  for (int n = 0; n < 200; ++n) {
    Chain c = random_chain(gen, 8, Joints::mixed);
    Vector start = random_angles(gen, c);
    for (Eigen::Index k = 0; k < c.dofs(); ++k)
      if (c.locked(k)) start(k) = uniform(gen, -3, 3);
    const Eigen::Vector3d target(uniform(gen, -8, 8), uniform(gen, -8, 8), uniform(gen, -8, 8));  // often unreachable
    const auto r = ik::ccd<double>(c, target, start, {});
    EXPECT_TRUE(within_limits(c, r.angles, start, 0.0));
  }
}

TEST(ik_ccd, stiffness_slows_a_joint) {
  // A single hinge: one sweep turns it by (1 - stiffness) of the aligning angle.
  Chain c;
  c.rest_rotation = {Eigen::Matrix3d::Identity()};
  c.rest_offset = {Eigen::Vector3d::Zero()};
  c.length = Vector::Ones(1);
  c.locked = Eigen::Array<bool, 3, 1>(true, true, false);
  c.limited = Eigen::Array<bool, 3, 1>::Constant(false);
  c.min = Vector::Constant(3, -pi);
  c.max = Vector::Constant(3, pi);
  c.stiffness = Eigen::Vector3d(0, 0, 0.75);
  ik::CcdOptions<double> o;
  o.max_iterations = 1;
  o.max_angle = 10;
  const Eigen::Vector3d target(-std::sin(1.0), std::cos(1.0), 0);  // 1 radian about Z
  const auto r = ik::ccd<double>(c, target, Vector(), o);
  EXPECT_NEAR(r.angles(2), 0.25, 1e-12);
  EXPECT_EQ(r.iterations, 1);
  o.max_iterations = 200;
  EXPECT_TRUE(ik::ccd<double>(c, target, Vector(), o).converged);
}

TEST(ik_ccd, damping_caps_each_step) {
  std::mt19937 gen(6);
  const Chain c = random_chain(gen, 1, Joints::free, 0.0);
  ik::CcdOptions<double> o;
  o.max_iterations = 1;
  o.max_angle = 0.1;
  const Eigen::Vector3d target = c.rest_offset[0] + Eigen::Vector3d(1, 0, 0);  // 90 degrees away
  const auto r = ik::ccd<double>(c, target, Vector(), o);
  EXPECT_NEAR(Eigen::AngleAxisd(ik::joint_rotation(Eigen::Vector3d(r.angles))).angle(), 0.1, 1e-12);
}

TEST(ik_ccd, unreachable_target_straightens_toward_it) {
  std::mt19937 gen(7);
  const Chain c = random_chain(gen, 6, Joints::free);
  const Eigen::Vector3d root = c.rest_offset[0], dir = Eigen::Vector3d(1, 2, -1).normalized();
  const auto r = ik::ccd<double>(c, root + 100 * dir, Vector(), {});
  EXPECT_FALSE(r.converged);
  EXPECT_TRUE(r.angles.allFinite());
  const Eigen::Vector3d end = reference_end(c, r.angles);
  EXPECT_GT((end - root).normalized().dot(dir), 0.999);
  EXPECT_NEAR(r.error, (end - (root + 100 * dir)).norm(), 1e-9);
}

TEST(ik_ccd, bad_input_throws) {
  std::mt19937 gen(8);
  const Chain c = random_chain(gen, 3, Joints::free);
  const Eigen::Vector3d t(1, 1, 1);
  EXPECT_THROW(ik::ccd<double>(c, Eigen::Vector3d(std::nan(""), 0, 0), Vector(), {}), invalid_input);
  EXPECT_THROW(ik::ccd<double>(c, t, Vector::Zero(4), {}), invalid_input);
  ik::CcdOptions<double> o;
  o.max_angle = 0;
  EXPECT_THROW(ik::ccd<double>(c, t, Vector(), o), invalid_input);
  Chain empty;
  EXPECT_THROW(ik::ccd<double>(empty, t, Vector(), {}), invalid_input);
}
