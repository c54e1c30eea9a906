#include "marionette/ik/jacobian.h"

#include <Eigen/SVD>
#include <gtest/gtest.h>

#include "ik_testing.h"
#include "marionette/error.h"

using namespace marionette;
using namespace marionette::ik_testing;

namespace {

using Matrix = Eigen::MatrixXd;

// Central differences of the independent forward kinematics: position rows, and
// rotation rows from the rotation vector of R(+h) R(-h)^T / (2 h).
Matrix finite_difference_jacobian(const Chain& c, const Vector& angles, double h) {
  Matrix J(6, c.dofs());
  for (Eigen::Index k = 0; k < c.dofs(); ++k) {
    Vector plus = angles, minus = angles;
    plus(k) += h;
    minus(k) -= h;
    Eigen::Affine3d Fp, Fm;
    const auto Pp = reference_joints(c, plus, &Fp), Pm = reference_joints(c, minus, &Fm);
    J.col(k).head<3>() = (Pp.bottomRows<1>() - Pm.bottomRows<1>()).transpose() / (2 * h);
    const Eigen::AngleAxisd d(Fp.linear() * Fm.linear().transpose());
    J.col(k).tail<3>() = d.axis() * d.angle() / (2 * h);
  }
  return J;
}

}  // namespace

TEST(ik_jacobian, matches_central_differences) {
  std::mt19937 gen(1);
  for (int n = 0; n < 200; ++n) {
    const Chain c = random_chain(gen, 1 + n % 15, Joints::free, 1.0, 0.5);
    Vector angles = random_angles(gen, c, pi);
    if (n % 4 == 0)  // some joints within 1e-3 of gimbal lock (z = +-pi/2)
      for (Eigen::Index i = 0; i < c.bones(); i += 2) angles(3 * i + 2) = pi / 2 - 1e-3;
    Matrix J(6, c.dofs());
    ik::jacobian<double>(c, angles, true, J);
    const Matrix F = finite_difference_jacobian(c, angles, 1e-5);
    const double scale = ik::reach(c);
    EXPECT_LT((J.topRows<3>() - F.topRows<3>()).cwiseAbs().maxCoeff(), 1e-7 * scale) << n;
    EXPECT_LT((J.bottomRows<3>() - F.bottomRows<3>()).cwiseAbs().maxCoeff(), 1e-7) << n;
    Matrix P(3, c.dofs());
    ik::jacobian<double>(c, angles, false, P);
    EXPECT_EQ(P, J.topRows<3>());
  }
}

TEST(ik_jacobian, straight_chain_loses_the_axial_direction) {
  // A straight chain cannot move its tip along itself: rank 2 (position rows).
  std::mt19937 gen(2);
  const Chain c = random_chain(gen, 5, Joints::free, 0.0, 0.0);
  Matrix J(3, c.dofs());
  ik::jacobian<double>(c, Vector::Zero(c.dofs()), false, J);
  const Eigen::JacobiSVD<Matrix> svd(J);
  EXPECT_GT(svd.singularValues()(1), 0.1);
  EXPECT_LT(svd.singularValues()(2), 1e-12);
  EXPECT_LT(J.row(1).norm(), 1e-12);  // the chain lies along Y
}

TEST(ik_jacobian, bad_input_throws) {
  std::mt19937 gen(3);
  const Chain c = random_chain(gen, 3, Joints::free);
  Matrix J(3, 9), wrong(6, 9);
  EXPECT_THROW(ik::jacobian<double>(c, Vector::Zero(9), false, wrong), invalid_input);
  EXPECT_THROW(ik::jacobian<double>(c, Vector::Zero(10), false, J), invalid_input);
}
