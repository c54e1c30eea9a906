#include "marionette/ik/jacobian_ik.h"

#include <gtest/gtest.h>

#include "ik_testing.h"
#include "marionette/error.h"

using namespace marionette;
using namespace marionette::ik_testing;
using Method = ik::JacobianMethod;

namespace {

const char* name(Method m) {
  switch (m) {
    case Method::left_pinv: return "left_pinv";
    case Method::right_pinv: return "right_pinv";
    case Method::dls: return "dls";
    case Method::sdls: return "sdls";
  }
  return "?";
}

SweepStats run_sweep(Method method, int bones, Joints joints, int cases, bool bent, int seed, int iterations) {
  std::mt19937 gen(seed);
  const Chain c = random_chain(gen, bones, joints);
  ik::JacobianOptions<double> o;
  o.method = method;
  o.max_iterations = iterations;
  return sweep(gen, c, cases, bent, std::string("jacobian ") + name(method) + joint_kind(joints),
               [&](const Eigen::Vector3d& target, const Vector& start, double tolerance) {
                 o.tolerance = tolerance;
                 return ik::jacobian_ik<double>(c, target, start, o);
               });
}

}  // namespace

constexpr Method methods[] = {Method::dls, Method::right_pinv, Method::left_pinv, Method::sdls};

// 1000 reachable targets per chain and start; the tolerance is 1e-4 of the reach.
TEST(ik_jacobian_ik, converges_on_random_reachable_targets) {
  for (Method m : methods)
    for (int bones : {3, 10})
      for (Joints joints : {Joints::free, Joints::limited})
        for (bool bent : {false, true}) {
          if (bones == 3 && joints == Joints::limited) continue;  // see below
          const SweepStats s = run_sweep(m, bones, joints, 1000, bent, 10 * bones + bent, 300);
          EXPECT_GE(s.rate(), 0.99) << name(m) << " " << bones << " bones";
          EXPECT_TRUE(s.limits_ok);
        }
}

// Local minima against limits (see ik_ccd.short_or_hinged_limited_chains).
TEST(ik_jacobian_ik, short_or_hinged_limited_chains) {
  for (Method m : methods)
    for (auto [bones, joints] : {std::pair{3, Joints::limited}, {3, Joints::mixed}, {10, Joints::mixed}})
      for (bool bent : {false, true}) {
        const SweepStats s = run_sweep(m, bones, joints, 1000, bent, 10 * bones + bent, 300);
        EXPECT_GE(s.rate(), 0.85) << name(m) << " " << bones << " bones";
        EXPECT_TRUE(s.limits_ok);
      }
}

TEST(ik_jacobian_ik, converges_on_long_chains) {
  // 50 joints, 200 targets per start and chain kind.
  for (Method m : methods)
    for (Joints joints : {Joints::free, Joints::limited, Joints::mixed})
      for (bool bent : {false, true}) {
        const SweepStats s = run_sweep(m, 50, joints, 200, bent, 500 + bent, 300);
        EXPECT_GE(s.rate(), 0.99) << name(m);
        EXPECT_TRUE(s.limits_ok);
      }
}

TEST(ik_jacobian_ik, locked_axes_never_move_and_limits_hold) {
  std::mt19937 gen(5);
  for (Method m : methods)
    for (int n = 0; n < 100; ++n) {
      Chain c = random_chain(gen, 8, Joints::mixed);
      c.stiffness(3 * (n % 8)) = 0.5;
      Vector start = random_angles(gen, c);
      for (Eigen::Index k = 0; k < c.dofs(); ++k)
        if (c.locked(k)) start(k) = uniform(gen, -3, 3);
      const Eigen::Vector3d target(uniform(gen, -8, 8), uniform(gen, -8, 8), uniform(gen, -8, 8));
      ik::JacobianOptions<double> o;
      o.method = m;
      o.rest_pull = n % 2 ? 0.3 : 0.0;
      const auto r = ik::jacobian_ik<double>(c, target, start, o);
      EXPECT_TRUE(within_limits(c, r.angles, start, 0.0)) << name(m);
      EXPECT_TRUE(r.angles.allFinite());
    }
}

TEST(ik_jacobian_ik, start_outside_the_limits_is_clamped_first) {
  std::mt19937 gen(6);
  const Chain c = random_chain(gen, 4, Joints::limited);
  Vector start = Vector::Constant(c.dofs(), 3.0);
  ik::JacobianOptions<double> o;
  o.max_iterations = 0;
  const auto r = ik::jacobian_ik<double>(c, reference_end(c, random_angles(gen, c)), start, o);
  EXPECT_EQ(r.iterations, 0);
  EXPECT_EQ(r.angles, c.max);
}

TEST(ik_jacobian_ik, rest_pull_stays_nearer_the_rest_pose) {
  // From a bent start, the null-space term pulls toward theta0 = 0 without giving up the
  // target: the final ||theta - theta0|| is smaller, the error below the tolerance in both.
  std::mt19937 gen(7);
  for (Method m : methods) {
    int nearer = 0, cases = 0;
    for (int n = 0; n < 100; ++n) {
      const Chain c = random_chain(gen, 8, n % 2 ? Joints::free : Joints::limited);
      const Eigen::Vector3d target = reference_end(c, random_angles(gen, c, 1.0));
      const Vector start = random_angles(gen, c, 1.0);
      ik::JacobianOptions<double> o;
      o.method = m;
      o.tolerance = 1e-5 * ik::reach(c);
      o.max_iterations = 500;
      const auto plain = ik::jacobian_ik<double>(c, target, start, o);
      o.rest_pull = 0.5;
      const auto pulled = ik::jacobian_ik<double>(c, target, start, o);
      if (!plain.converged || !pulled.converged) continue;
      ++cases;
      EXPECT_LT((reference_end(c, pulled.angles) - target).norm(), o.tolerance * 1.0000001);
      nearer += pulled.angles.norm() < plain.angles.norm();
    }
    EXPECT_GE(cases, 95) << name(m);
    EXPECT_EQ(nearer, cases) << name(m);
  }
}

TEST(ik_jacobian_ik, rest_pull_toward_custom_rest_angles) {
  std::mt19937 gen(8);
  const Chain c = random_chain(gen, 6, Joints::free);
  const Vector theta0 = random_angles(gen, c, 0.5);
  const Eigen::Vector3d target = reference_end(c, theta0 + random_angles(gen, c, 0.2));
  ik::JacobianOptions<double> o;
  o.tolerance = 1e-6 * ik::reach(c);
  o.max_iterations = 500;
  const auto plain = ik::jacobian_ik<double>(c, target, Vector(), o);
  o.rest_pull = 1.0;
  o.rest_angles = theta0;
  const auto pulled = ik::jacobian_ik<double>(c, target, Vector(), o);
  ASSERT_TRUE(plain.converged && pulled.converged);
  EXPECT_LT((pulled.angles - theta0).norm(), (plain.angles - theta0).norm());
}

TEST(ik_jacobian_ik, position_and_orientation_target) {
  // The target frame is the last bone's posed frame for random angles: reachable.
  std::mt19937 gen(9);
  for (Method m : methods) {
    int converged = 0;
    for (int n = 0; n < 200; ++n) {
      const Chain c = random_chain(gen, 6, Joints::free);
      const Vector truth = random_angles(gen, c, 1.0);
      Eigen::Affine3d last;
      const auto P = reference_joints(c, truth, &last);
      ik::JacobianOptions<double> o;
      o.method = m;
      o.tolerance = 1e-4 * ik::reach(c);
      o.max_iterations = 300;
      const auto r = ik::jacobian_ik<double>(c, P.bottomRows<1>().transpose(), Vector(), o,
                                            Eigen::Matrix3d(last.linear()));
      Eigen::Affine3d got;
      const auto G = reference_joints(c, r.angles, &got);
      const double angle = Eigen::AngleAxisd(got.linear() * last.linear().transpose()).angle();
      EXPECT_NEAR(r.orientation_error, angle, 1e-9);
      if (r.converged) {
        ++converged;
        EXPECT_LE(angle, o.orientation_tolerance * 1.0000001);
        EXPECT_LE((G.bottomRows<1>() - P.bottomRows<1>()).norm(), o.tolerance * 1.0000001);
      }
    }
    EXPECT_GE(converged, 198) << name(m);
  }
}

TEST(ik_jacobian_ik, singular_straight_chain_and_unreachable_targets_stay_finite) {
  std::mt19937 gen(10);
  const Chain c = random_chain(gen, 5, Joints::free, 0.0, 0.0);  // straight along Y at rest
  const Eigen::Vector3d root = c.rest_offset[0];
  for (Method m : methods) {
    ik::JacobianOptions<double> o;
    o.method = m;
    // Beyond the tip on the chain's own line: J cannot move it along the line.
    auto r = ik::jacobian_ik<double>(c, root + Eigen::Vector3d(0, 2 * ik::reach(c), 0), Vector(), o);
    EXPECT_TRUE(r.angles.allFinite()) << name(m);
    EXPECT_NEAR(r.error, ik::reach(c), 1e-9) << name(m);
    // Far off to the side: the chain straightens toward it (the pseudo-inverses, undamped,
    // crawl near the singular straight pose: they need only get closer).
    const Eigen::Vector3d dir = Eigen::Vector3d(1, -0.5, 2).normalized();
    o.max_iterations = 300;
    r = ik::jacobian_ik<double>(c, root + 50 * dir, Vector(), o);
    EXPECT_TRUE(r.angles.allFinite()) << name(m);
    const double alignment = (reference_end(c, r.angles) - root).normalized().dot(dir);
    EXPECT_GT(alignment, m == Method::dls || m == Method::sdls ? 0.999 : 0.5) << name(m);
    EXPECT_LT(r.error, (reference_end(c, Vector::Zero(c.dofs())) - (root + 50 * dir)).norm()) << name(m);
  }
}

TEST(ik_jacobian_ik, float_solves) {
  std::mt19937 gen(11);
  const Chain c = random_chain(gen, 10, Joints::free);
  const ik::Chain<float> f = float_chain(c);
  int converged = 0;
  for (int n = 0; n < 200; ++n) {
    const Eigen::Vector3d target = reference_end(c, random_angles(gen, c));
    ik::JacobianOptions<float> o;
    o.tolerance = 1e-4f * ik::reach(f);
    const auto r = ik::jacobian_ik<float>(f, target.cast<float>(), ik::Vector<float>(), o);
    converged += r.converged && (reference_end(c, r.angles.cast<double>()) - target).norm() < 2e-4 * ik::reach(c);
  }
  EXPECT_GE(converged, 198);
}

TEST(ik_jacobian_ik, bad_input_throws) {
  std::mt19937 gen(12);
  const Chain c = random_chain(gen, 3, Joints::free);
  const Eigen::Vector3d t(1, 1, 1);
  EXPECT_THROW(ik::jacobian_ik<double>(c, Eigen::Vector3d(0, std::nan(""), 0), Vector(), {}), invalid_input);
  EXPECT_THROW(ik::jacobian_ik<double>(c, t, Vector::Zero(8), {}), invalid_input);
  auto with = [&](auto&& edit) {
    ik::JacobianOptions<double> o;
    edit(o);
    return o;
  };
  EXPECT_THROW(ik::jacobian_ik<double>(c, t, Vector(), with([](auto& o) { o.rest_pull = 1.5; })), invalid_input);
  EXPECT_THROW(ik::jacobian_ik<double>(c, t, Vector(), with([](auto& o) { o.max_step_angle = 0; })), invalid_input);
  EXPECT_THROW(ik::jacobian_ik<double>(c, t, Vector(), with([](auto& o) { o.rest_angles = Vector::Zero(4); })),
               invalid_input);
  EXPECT_THROW(ik::jacobian_ik<double>(c, t, Vector(), with([](auto& o) { o.damping = -1; })), invalid_input);
  EXPECT_THROW(ik::jacobian_ik<double>(c, t, Vector(), {}, Eigen::Matrix3d(2 * Eigen::Matrix3d::Identity())),
               invalid_input);
  Chain bad = c;
  bad.min(0) = 1;
  bad.max(0) = 0;
  bad.limited(0) = true;
  EXPECT_THROW(ik::jacobian_ik<double>(bad, t, Vector(), {}), invalid_input);
}

// A JacobianSolver reused across targets, starts and both target kinds gives exactly what
// one jacobian_ik call per solve gives: no state carries over from one solve to the next.
TEST(ik_jacobian_ik, prepared_solver_matches_one_call_per_solve) {
  std::mt19937 gen(13);
  for (Method m : methods)
    for (double pull : {0.0, 0.3}) {
      const Chain c = random_chain(gen, 12, Joints::mixed);
      ik::JacobianOptions<double> o;
      o.method = m;
      o.rest_pull = pull;
      o.tolerance = 1e-4 * ik::reach(c);
      ik::JacobianSolver<double> solver(c, o);
      for (int n = 0; n < 40; ++n) {
        const Vector start = n % 2 ? random_angles(gen, c) : Vector();
        const Vector goal = random_angles(gen, c);
        Eigen::Affine3d last;
        const Eigen::Vector3d target = reference_joints(c, goal, &last).bottomRows<1>().transpose();
        std::optional<Eigen::Matrix3d> rotation;
        if (n % 3 == 0) rotation = last.linear();
        const auto a = solver.solve(target, start, rotation);
        const auto b = ik::jacobian_ik<double>(c, target, start, o, rotation);
        EXPECT_EQ((a.angles - b.angles).cwiseAbs().maxCoeff(), 0.0) << name(m) << " " << n;
        EXPECT_EQ(a.iterations, b.iterations);
        EXPECT_EQ(a.error, b.error);
        EXPECT_EQ(a.converged, b.converged);
      }
    }
}

TEST(ik_jacobian_ik, prepared_solver_checks_chain_and_options_once) {
  std::mt19937 gen(14);
  const Chain c = random_chain(gen, 3, Joints::free);
  ik::JacobianOptions<double> o;
  o.rest_pull = 2;
  EXPECT_THROW((ik::JacobianSolver<double>{c, o}), invalid_input);
  Chain bad = c;
  bad.length(1) = 0;
  EXPECT_THROW(ik::JacobianSolver<double>{bad}, invalid_input);
  ik::JacobianSolver<double> solver(c);
  EXPECT_THROW(solver.solve(Eigen::Vector3d(std::nan(""), 0, 0), Vector()), invalid_input);
  EXPECT_THROW(solver.solve(Eigen::Vector3d(1, 0, 0), Vector::Zero(5)), invalid_input);
  // Still usable after a refused call.
  EXPECT_TRUE(std::isfinite(solver.solve(Eigen::Vector3d(0.5, 0.5, 0), Vector()).error));
}

// Long, nearly straight chains and targets near the rest pose (a rig's tail or spine, the
// add-on's benchmark): a step that overshoots is retried with half the step it took, so
// that no solve spends iterations rejecting the same too-long step.
TEST(ik_jacobian_ik, rejected_steps_shrink_at_once) {
  std::mt19937 gen(15);
  for (int bones : {30, 100}) {
    const Chain c = curved_chain(bones, 5.0);
    ik::JacobianOptions<double> o;
    o.tolerance = 1e-5;  // the add-on's default
    int worst = 0, total = 0, converged = 0;
    for (int n = 0; n < 60; ++n) {
      const Vector goal = random_angles(gen, c, std::min(0.6, 3.0 / bones));
      const auto r = ik::jacobian_ik<double>(c, reference_end(c, goal), Vector(), o);
      worst = std::max(worst, r.iterations);
      total += r.iterations;
      converged += r.converged;
    }
    EXPECT_EQ(converged, 60) << bones;
    EXPECT_LE(worst, 8) << bones;
    std::printf("jacobian dls %d bones near rest: %.2f iterations on average, %d at most\n", bones, total / 60.0, worst);
  }
}
