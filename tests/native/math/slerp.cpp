#include "marionette/math/slerp.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "interpolation_testing.h"
#include "marionette/error.h"

using namespace marionette;
using namespace marionette::testing;

namespace {

Quaternions run(const Quaternions& A, const Quaternions& B, const Eigen::VectorXd& U) {
  Quaternions Q(std::max({A.rows(), B.rows(), U.rows()}), 4);
  slerp<double>(A, B, U, Q);
  return Q;
}

Quaternions one(const Eigen::Quaterniond& q) { return quaternion_row(q); }

// Angle between two unit quaternions as 4-vectors (half the rotation angle between them).
double arc(const Eigen::RowVector4d& p, const Eigen::RowVector4d& q) {
  return 2.0 * std::atan2((p - q).norm(), (p + q).norm());
}

// Random pairs, about half of them with a.b < 0.
void random_pairs(std::mt19937& gen, int count, Quaternions& A, Quaternions& B) {
  A.resize(count, 4);
  B.resize(count, 4);
  for (int i = 0; i < count; ++i) {
    A.row(i) = quaternion_row(random_quaternion(gen));
    B.row(i) = quaternion_row(random_quaternion(gen));
  }
}

}  // namespace

TEST(slerp, endpoints) {
  std::mt19937 gen(1);
  Quaternions A, B;
  random_pairs(gen, 500, A, B);
  const Quaternions Q0 = run(A, B, Eigen::VectorXd::Zero(1));
  const Quaternions Q1 = run(A, B, Eigen::VectorXd::Ones(1));
  for (int i = 0; i < A.rows(); ++i) {
    const double sign = A.row(i).dot(B.row(i)) < 0 ? -1.0 : 1.0;  // b flipped to a's side
    EXPECT_LT((Q0.row(i) - A.row(i)).norm(), 1e-15);
    EXPECT_LT((Q1.row(i) - sign * B.row(i)).norm(), 1e-15);
  }
}

TEST(slerp, matches_eigen_slerp) {
  // Eigen::Quaternion::slerp (acos-based, shortest arc) is an independent implementation.
  std::mt19937 gen(2);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  Quaternions A, B;
  random_pairs(gen, 2000, A, B);
  Eigen::VectorXd u(A.rows());
  for (auto& x : u) x = U(gen);
  const Quaternions Q = run(A, B, u);
  for (int i = 0; i < A.rows(); ++i) {
    const Eigen::Quaterniond want = row_quaternion(A, i).slerp(u(i), row_quaternion(B, i));
    EXPECT_LT((Q.row(i) - quaternion_row(want)).norm(), 1e-12) << "pair " << i;
    EXPECT_NEAR(Q.row(i).norm(), 1.0, 1e-14);
  }
}

TEST(slerp, constant_angular_speed) {
  std::mt19937 gen(3);
  const int steps = 64;
  const Eigen::VectorXd u = Eigen::VectorXd::LinSpaced(steps + 1, 0.0, 1.0);
  for (int trial = 0; trial < 50; ++trial) {
    const Quaternions a = one(random_quaternion(gen)), b = one(random_quaternion(gen));
    const Quaternions Q = run(a, b, u);
    const double total = std::min(arc(a.row(0), b.row(0)), arc(a.row(0), -b.row(0)));
    for (int k = 0; k < steps; ++k) EXPECT_NEAR(arc(Q.row(k), Q.row(k + 1)), total / steps, 1e-13);
  }
}

TEST(slerp, closed_form_along_one_axis_from_tiny_to_large_angles) {
  // b = a exp(theta/2 axis): slerp(a, b, u) = a exp(u theta/2 axis), also for u outside [0, 1].
  std::mt19937 gen(4);
  const std::vector<double> angles = {1e-12, 1e-9, 1e-6, 1e-4, 1e-2, 0.5, 2.0, 3.1};
  const Eigen::VectorXd u = Eigen::VectorXd::LinSpaced(41, -0.5, 1.5);
  for (double theta : angles) {
    const Eigen::Quaterniond a = random_quaternion(gen);
    const Eigen::Vector3d axis = random_unit_vector(gen);
    const Eigen::Quaterniond b = a * Eigen::Quaterniond(Eigen::AngleAxisd(theta, axis));
    const Quaternions Q = run(one(a), one(b), u);
    ASSERT_TRUE(Q.allFinite()) << "theta " << theta;
    for (int k = 0; k < u.size(); ++k) {
      const Eigen::Quaterniond want = a * Eigen::Quaterniond(Eigen::AngleAxisd(u(k) * theta, axis));
      EXPECT_LT((Q.row(k) - quaternion_row(want)).norm(), 2e-15) << "theta " << theta << " u " << u(k);
    }
  }
}

TEST(slerp, matches_libm_closed_form_over_many_turns) {
  // Far outside [0, 1] the angle u W runs over many turns: the kernel's own sin/cos
  // (|u W| up to 2^20) and libm beyond it must both follow the closed form.
  std::mt19937 gen(9);
  const std::vector<double> us = {-3e7, -2.5e6, -7e5, -1e5, -333.3, 40.25, 9e4, 6e5, 1.2e6, 4e6, 1e8};
  for (double theta : {1e-3, 0.5, 2.0, 3.1}) {
    const Eigen::Quaterniond a = random_quaternion(gen);
    const Eigen::Vector3d axis = random_unit_vector(gen);
    const Eigen::Quaterniond b = a * Eigen::Quaterniond(Eigen::AngleAxisd(theta, axis));
    Eigen::VectorXd u(us.size());
    for (size_t k = 0; k < us.size(); ++k) u(k) = us[k];
    const Quaternions Q = run(one(a), one(b), u);
    for (int k = 0; k < u.size(); ++k) {
      // The half angle u theta / 2 reduced in long double, then the closed form a exp(u theta/2 axis).
      const long double half = std::fmod(static_cast<long double>(u(k)) * theta / 2, 2 * M_PIl);
      const Eigen::Quaterniond step(static_cast<double>(std::cos(half)),
                                    static_cast<double>(std::sin(half)) * axis.x(),
                                    static_cast<double>(std::sin(half)) * axis.y(),
                                    static_cast<double>(std::sin(half)) * axis.z());
      // b's rounding moves W by ~eps, which u scales: a few ulps of |u|.
      const double tol = 1e-15 * (8 + std::abs(u(k)));
      EXPECT_LT((Q.row(k) - quaternion_row(a * step)).norm(), tol) << "theta " << theta << " u " << u(k);
      EXPECT_NEAR(Q.row(k).norm(), 1.0, tol);
    }
  }
}

TEST(slerp, takes_the_shorter_arc) {
  std::mt19937 gen(5);
  Quaternions A, B;
  random_pairs(gen, 300, A, B);
  const Eigen::VectorXd u = Eigen::VectorXd::Constant(1, 0.3);
  const Quaternions Q = run(A, B, u), Qneg = run(A, -B, u);
  for (int i = 0; i < A.rows(); ++i) {
    EXPECT_EQ(Q.row(i), Qneg.row(i));  // b and -b are the same rotation
    // The rotation from a to q(u) is u times the (at most 180 degree) rotation from a to b.
    const double whole = rotation_vector(row_quaternion(A, i).conjugate() * row_quaternion(B, i)).norm();
    const double part = rotation_vector(row_quaternion(A, i).conjugate() * row_quaternion(Q, i)).norm();
    EXPECT_LE(whole, M_PI + 1e-12);
    EXPECT_NEAR(part, 0.3 * whole, 1e-12);
  }
}

TEST(slerp, antipodal_and_near_antipodal_inputs) {
  std::mt19937 gen(6);
  const Eigen::VectorXd u = Eigen::VectorXd::LinSpaced(11, 0.0, 1.0);
  for (int trial = 0; trial < 100; ++trial) {
    const Eigen::Quaterniond a = random_quaternion(gen);
    // b = -a is the same rotation: the result stays a.
    const Quaternions Q = run(one(a), one(Eigen::Quaterniond(-a.coeffs())), u);
    for (int k = 0; k < u.size(); ++k) EXPECT_LT((Q.row(k) - quaternion_row(a)).norm(), 1e-15);
    // 180 degrees apart (a.b = 0) give or take 1e-9 rad: finite, unit, on a 90 degree arc.
    const double theta = M_PI + (trial % 2 ? 1e-9 : -1e-9);
    const Eigen::Quaterniond b = a * Eigen::Quaterniond(Eigen::AngleAxisd(theta, random_unit_vector(gen)));
    const Quaternions P = run(one(a), one(b), u);
    ASSERT_TRUE(P.allFinite());
    for (int k = 0; k < u.size(); ++k) {
      EXPECT_NEAR(P.row(k).norm(), 1.0, 1e-14);
      EXPECT_NEAR(arc(quaternion_row(a), P.row(k)), u(k) * M_PI / 2, 1e-8);
    }
  }
}

TEST(slerp, broadcasts_single_rows) {
  std::mt19937 gen(7);
  Quaternions A, B;
  random_pairs(gen, 20, A, B);
  Eigen::VectorXd u = Eigen::VectorXd::LinSpaced(20, -0.2, 1.2);
  const Quaternions all_a = run(A.topRows(1), B, u), all_u = run(A, B, u.head(1));
  for (int i = 0; i < 20; ++i) {
    EXPECT_EQ(all_a.row(i), run(A.topRows(1), B.row(i), u.segment(i, 1)));
    EXPECT_EQ(all_u.row(i), run(A.row(i), B.row(i), u.head(1)));
  }
}

TEST(slerp, float_agrees_with_double) {
  std::mt19937 gen(8);
  Quaternions A, B;
  random_pairs(gen, 1000, A, B);
  Eigen::VectorXd u = Eigen::VectorXd::LinSpaced(1000, -0.5, 1.5);
  using QuaternionsF = Eigen::Matrix<float, Eigen::Dynamic, 4, Eigen::RowMajor>;
  const QuaternionsF Af = A.cast<float>(), Bf = B.cast<float>();
  QuaternionsF Qf(1000, 4);
  slerp<float>(Af, Bf, u.cast<float>(), Qf);
  // Compare with double slerp of the float-rounded inputs.
  const Quaternions Q = run(Af.cast<double>().rowwise().normalized(),
                            Bf.cast<double>().rowwise().normalized(), u.cast<float>().cast<double>());
  EXPECT_LT((Qf.cast<double>() - Q).cwiseAbs().maxCoeff(), 2e-6);
}

TEST(slerp, rejects_bad_input) {
  const Quaternions a = one(Eigen::Quaterniond::Identity());
  Quaternions longer = a * (1.0 + 2 * unit_quaternion_tolerance);
  const Eigen::VectorXd u = Eigen::VectorXd::Constant(1, 0.5);
  EXPECT_THROW(run(a, longer, u), invalid_input);
  Quaternions nan = a;
  nan(0, 2) = NAN;
  EXPECT_THROW(run(nan, a, u), invalid_input);
  EXPECT_THROW(run(a, a, Eigen::VectorXd::Constant(1, NAN)), invalid_input);
  Quaternions two(2, 4), three(3, 4);
  two << a, a;
  three << a, a, a;
  EXPECT_THROW(run(two, three, u), invalid_input);
  // Within the tolerance is accepted and treated as normalised.
  Quaternions close = a * (1.0 + 0.5 * unit_quaternion_tolerance);
  EXPECT_LT((run(a, close, u) - a).norm(), 1e-15);
}
