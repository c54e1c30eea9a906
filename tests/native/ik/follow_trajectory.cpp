#include "marionette/ik/follow_trajectory.h"

#include <gtest/gtest.h>

#include "ik_testing.h"
#include "marionette/error.h"

using namespace marionette;
using namespace marionette::ik_testing;

namespace {

// The largest change of any angle between consecutive solutions.
double largest_jump(const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>& A) {
  double jump = 0;
  for (Eigen::Index k = 1; k < A.rows(); ++k) jump = std::max(jump, (A.row(k) - A.row(k - 1)).cwiseAbs().maxCoeff());
  return jump;
}

}  // namespace

TEST(ik_follow_trajectory, smooth_path_gives_small_steps_without_flips) {
  std::mt19937 gen(1);
  for (auto solver : {ik::TrajectorySolver::jacobian, ik::TrajectorySolver::ccd}) {
    for (int n = 0; n < 10; ++n) {
      const Chain c = random_chain(gen, 6, n % 2 ? Joints::free : Joints::limited);
      const Vector start = random_angles(gen, c, 0.5);
      const double L = ik::reach(c);
      // A smooth closed path that is reachable within the limits: the end effector of
      // angles start + 0.4 sin(2 pi t) d + 0.3 (1 - cos(2 pi t)) e, clamped, 200 frames.
      const Vector d = random_angles(gen, c, 1.0), e = random_angles(gen, c, 1.0);
      Rows3<double> P(200, 3);
      for (int k = 0; k < 200; ++k) {
        const double t = 2 * pi * k / 200;
        Vector a = start + 0.4 * std::sin(t) * d + 0.3 * (1 - std::cos(t)) * e;
        for (Eigen::Index j = 0; j < a.size(); ++j)
          if (c.limited(j)) a(j) = std::clamp(a(j), c.min(j), c.max(j));
        P.row(k) = reference_end(c, a).transpose();
      }
      ik::TrajectoryOptions<double> o;
      o.solver = solver;
      o.jacobian.tolerance = o.ccd.tolerance = 1e-5 * L;
      o.ccd.max_angle = 0.05;  // CCD's damping is what keeps it smooth
      o.ccd.max_iterations = 500;
      const auto r = ik::follow_trajectory<double>(c, P, start, o);
      EXPECT_GE(r.converged.count(), solver == ik::TrajectorySolver::ccd ? 190 : 198);
      for (Eigen::Index k = 0; k < P.rows(); ++k)
        if (r.converged(k)) {
          EXPECT_LT((reference_end(c, r.angles.row(k).transpose()) - P.row(k).transpose()).norm(), 1.0000001e-5 * L);
        }
      // A flip (another solution branch) moves some joint by a large angle in one frame; the
      // path itself moves each angle by at most ~0.013 per frame. CCD, greedy per joint, wanders more.
      EXPECT_LT(largest_jump(r.angles), solver == ik::TrajectorySolver::ccd ? 0.4 : 0.1) << n << (solver == ik::TrajectorySolver::ccd ? " ccd" : " jacobian");
    }
  }
}

TEST(ik_follow_trajectory, large_jumps_are_subdivided) {
  // Two far targets: with max_step 0.02 L the solver runs many sub-steps (iterations add up),
  // and reaches the same place as a direct solve would.
  std::mt19937 gen(2);
  const Chain c = random_chain(gen, 8, Joints::free);
  const double L = ik::reach(c);
  Rows3<double> P(2, 3);
  P.row(0) = reference_end(c, random_angles(gen, c, 0.8)).transpose();
  P.row(1) = reference_end(c, random_angles(gen, c, 0.8)).transpose();
  ik::TrajectoryOptions<double> fine, coarse;
  fine.max_step = 0.02;
  coarse.max_step = 100;
  const auto a = ik::follow_trajectory<double>(c, P, Vector(), fine);
  const auto b = ik::follow_trajectory<double>(c, P, Vector(), coarse);
  EXPECT_TRUE(a.converged.all() && b.converged.all());
  const double gap = (P.row(1) - P.row(0)).norm();
  EXPECT_GE(a.iterations(1), int(gap / (0.02 * L)));
  EXPECT_LT(b.iterations(1), a.iterations(1));
}

TEST(ik_follow_trajectory, limb_keeps_its_bend_side) {
  std::mt19937 gen(3);
  Chain c = random_chain(gen, 2, Joints::free, 0.0, 0.0);
  c.rest_rotation[1] = Eigen::AngleAxisd(-0.2, Eigen::Vector3d::UnitX()).toRotationMatrix();  // a bent rest knee
  const Eigen::Vector3d root = c.rest_offset[0];
  // The target swings through the straight limb and out of reach and back.
  Rows3<double> P(100, 3);
  for (int k = 0; k < 100; ++k)
    P.row(k) = (root + Eigen::Vector3d(0.3, 1.0, 0.2).normalized() * (c.length.sum() * (0.75 + 0.35 * std::sin(0.1 * k))))
                   .transpose();
  ik::TrajectoryOptions<double> o;
  o.solver = ik::TrajectorySolver::limb;
  o.poles = Rows3<double>(1, 3);
  o.poles.row(0) = (root + Eigen::Vector3d(0, 0, 3)).transpose();
  const auto r = ik::follow_trajectory<double>(c, P, Vector(), o);
  EXPECT_LT(largest_jump(r.angles), 0.5);
  EXPECT_TRUE(r.angles.allFinite());
}

TEST(ik_follow_trajectory, bad_input_throws) {
  std::mt19937 gen(4);
  const Chain c = random_chain(gen, 3, Joints::free);
  Rows3<double> P = Rows3<double>::Zero(3, 3);
  ik::TrajectoryOptions<double> o;
  o.max_step = 0;
  EXPECT_THROW(ik::follow_trajectory<double>(c, P, Vector(), o), invalid_input);
  P(1, 1) = std::nan("");
  EXPECT_THROW(ik::follow_trajectory<double>(c, P, Vector(), {}), invalid_input);
  P(1, 1) = 0;
  EXPECT_THROW(ik::follow_trajectory<double>(c, P, Vector::Zero(2), {}), invalid_input);
  o = {};
  o.solver = ik::TrajectorySolver::limb;
  EXPECT_THROW(ik::follow_trajectory<double>(c, P, Vector(), o), invalid_input);  // 3 bones
}
