#include "marionette/ik/forward_kinematics.h"

#include <gtest/gtest.h>

#include "ik_testing.h"
#include "marionette/error.h"

using namespace marionette;
using namespace marionette::ik_testing;

TEST(ik_forward_kinematics, planar_chain_closed_form) {
  // Straight connected bones along Y, turning about Z only: the tip is
  // sum_i l_i (-sin T_i, cos T_i, 0) with T_i the cumulative angle, plus the root.
  std::mt19937 gen(1);
  for (int n = 0; n < 200; ++n) {
    const int bones = 1 + n % 12;
    Chain c = random_chain(gen, bones, Joints::free, 0.0, 0.0);
    Vector angles = Vector::Zero(c.dofs());
    Eigen::Vector3d expected = c.rest_offset[0];
    double cumulative = 0;
    for (int i = 0; i < bones; ++i) {
      angles(3 * i + 2) = uniform(gen, -pi, pi);
      cumulative += angles(3 * i + 2);
      expected += c.length(i) * Eigen::Vector3d(-std::sin(cumulative), std::cos(cumulative), 0);
    }
    Rows3<double> P(bones + 1, 3);
    ik::forward_kinematics<double>(c, angles, P);
    EXPECT_LT((P.row(bones).transpose() - expected).norm(), 1e-13);
  }
}

TEST(ik_forward_kinematics, matches_affine_products) {
  std::mt19937 gen(2);
  for (int n = 0; n < 300; ++n) {
    const Chain c = random_chain(gen, 1 + n % 20, Joints::free, 1.0, 0.5);
    const Vector angles = random_angles(gen, c, pi);
    ik::Pose<double> pose;
    ik::forward_kinematics<double>(c, angles, pose);
    Eigen::Affine3d last;
    const auto P = reference_joints(c, angles, &last);
    EXPECT_LT((pose.joints.transpose() - P).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT((pose.frames.back() - last.linear()).norm(), 1e-12);
    for (const auto& F : pose.frames) EXPECT_LT((F.transpose() * F - Eigen::Matrix3d::Identity()).norm(), 1e-13);
    EXPECT_LT((pose.axes.colwise().norm().array() - 1).abs().maxCoeff(), 1e-13);
  }
}

TEST(ik_forward_kinematics, float_agrees_with_double) {
  std::mt19937 gen(3);
  const Chain c = random_chain(gen, 10, Joints::free, 1.0, 0.3);
  const Vector angles = random_angles(gen, c, pi);
  const ik::Chain<float> f = float_chain(c);
  Rows3<float> P(11, 3);
  ik::forward_kinematics<float>(f, angles.cast<float>(), P);
  EXPECT_LT((P.cast<double>() - reference_joints(c, angles)).cwiseAbs().maxCoeff(), 1e-5);
}

TEST(ik_forward_kinematics, bad_input_throws) {
  std::mt19937 gen(4);
  const Chain c = random_chain(gen, 3, Joints::free);
  Rows3<double> P(4, 3), wrong(3, 3);
  EXPECT_THROW(ik::forward_kinematics<double>(c, Vector::Zero(8), P), invalid_input);
  EXPECT_THROW(ik::forward_kinematics<double>(c, Vector::Zero(9), wrong), invalid_input);
  Vector nan = Vector::Zero(9);
  nan(4) = std::nan("");
  EXPECT_THROW(ik::forward_kinematics<double>(c, nan, P), invalid_input);
  Chain zero = c;
  zero.length(0) = 0;
  EXPECT_THROW(ik::forward_kinematics<double>(zero, Vector::Zero(9), P), invalid_input);
}

// Angles far from 0, on the quadrant boundaries of the sine/cosine reduction (multiples of
// pi/2 and just off them), and beyond 1e5 (where libm takes over): the same joints as the
// AngleAxis products.
TEST(ik_forward_kinematics, large_and_boundary_angles) {
  std::mt19937 gen(5);
  const double specials[] = {0.0, pi / 4, pi / 2, -pi / 2, pi, -pi, 3 * pi / 2, 2 * pi, 1e-300, 123.0 * pi / 2};
  for (int n = 0; n < 200; ++n) {
    const Chain c = random_chain(gen, 1 + n % 25, Joints::free, 1.0, 0.5);
    Vector angles = random_angles(gen, c, pi);
    for (Eigen::Index k = 0; k < angles.size(); ++k) {
      switch ((n + k) % 5) {
        case 0: angles(k) = specials[(n + k) % 10] + (k % 2 ? 1e-12 : 0.0); break;
        case 1: angles(k) += 2 * pi * std::round(uniform(gen, -50, 50)); break;
        case 2: angles(k) = uniform(gen, -1e4, 1e4); break;
        case 3: if (n % 7 == 0) angles(k) = uniform(gen, 2e5, 1e7) * (k % 2 ? 1 : -1); break;
        default: break;
      }
    }
    ik::Pose<double> pose;
    ik::forward_kinematics<double>(c, angles, pose);
    // The reference reduces the angles itself (std::sin/cos inside AngleAxis): allow for
    // the ulps of a 1e7 angle.
    const double tol = angles.cwiseAbs().maxCoeff() > 1e5 ? 1e-8 : 1e-11;
    EXPECT_LT((pose.joints.transpose() - reference_joints(c, angles)).cwiseAbs().maxCoeff(), tol) << n;
  }
}
