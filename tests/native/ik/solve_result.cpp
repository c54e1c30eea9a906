#include "marionette/ik/solve_result.h"

#include <gtest/gtest.h>

#include "ik_testing.h"
#include "marionette/ik/ccd.h"
#include "marionette/ik/jacobian_ik.h"

using namespace marionette;
using namespace marionette::ik_testing;

// Every solver reports what its angles do: the quaternions are those of the angles
// (Eigen's AngleAxis products), error the end effector's distance, converged its test.
TEST(ik_solve_result, reports_what_the_angles_do) {
  std::mt19937 gen(1);
  for (int n = 0; n < 200; ++n) {
    const Chain c = random_chain(gen, 5, Joints::mixed);
    const Eigen::Vector3d target = reference_end(c, random_angles(gen, c)) + (n % 3 == 0 ? 5 : 0) * Eigen::Vector3d::UnitX();
    ik::CcdOptions<double> o;
    o.tolerance = 1e-3;
    const auto results = {ik::ccd<double>(c, target, Vector(), o), ik::jacobian_ik<double>(c, target, Vector(), {})};
    for (const auto& r : results) {
      ASSERT_EQ(r.rotations.rows(), 5);
      for (int i = 0; i < 5; ++i) {
        const Eigen::Quaterniond q(r.rotations(i, 0), r.rotations(i, 1), r.rotations(i, 2), r.rotations(i, 3));
        const Eigen::Matrix3d R = (Eigen::AngleAxisd(r.angles(3 * i), Eigen::Vector3d::UnitX()) *
                                   Eigen::AngleAxisd(r.angles(3 * i + 2), Eigen::Vector3d::UnitZ()) *
                                   Eigen::AngleAxisd(r.angles(3 * i + 1), Eigen::Vector3d::UnitY()))
                                      .toRotationMatrix();
        EXPECT_LT((q.toRotationMatrix() - R).norm(), 1e-13);
      }
      const double error = (reference_end(c, r.angles) - target).norm();
      EXPECT_NEAR(r.error, error, 1e-12);
      EXPECT_EQ(r.orientation_error, 0.0);
    }
  }
}
