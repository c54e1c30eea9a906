#include "marionette/math/quaternion_spline.h"

#include <gtest/gtest.h>

#include <cmath>

#include "interpolation_testing.h"
#include "marionette/error.h"

using namespace marionette;
using namespace marionette::testing;

namespace {

using Spline = QuaternionSpline<double>;

struct Keys {
  Quaternions q;
  Eigen::VectorXd t;
};

// K random keys, each within `spread` radians of the previous rotation (random
// signs), at strictly increasing times with gaps in [0.2, 2].
Keys random_keys(std::mt19937& gen, int K, double spread = 2.5) {
  std::uniform_real_distribution<double> gap(0.2, 2.0), angle(0.1, spread), coin(0.0, 1.0);
  Keys k{Quaternions(K, 4), Eigen::VectorXd(K)};
  Eigen::Quaterniond q = random_quaternion(gen);
  double t = gap(gen) - 1.0;
  for (int i = 0; i < K; ++i) {
    k.q.row(i) = quaternion_row(q) * (coin(gen) < 0.5 ? -1.0 : 1.0);
    k.t(i) = t;
    q = q * Eigen::Quaterniond(Eigen::AngleAxisd(angle(gen), random_unit_vector(gen)));
    t += gap(gen);
  }
  return k;
}

Quaternions at(const Spline& s, const Eigen::VectorXd& t) {
  Quaternions Q(t.size(), 4);
  s.evaluate(t, Q);
  return Q;
}

Eigen::Quaterniond at(const Spline& s, double t) {
  return row_quaternion(at(s, Eigen::VectorXd::Constant(1, t)), 0);
}

Eigen::Vector3d omega(const Spline& s, double t) {
  Spline::Vectors W(1, 3);
  s.angular_velocity(Eigen::VectorXd::Constant(1, t), W);
  return W.row(0).transpose();
}

// World-frame angular velocity from two rotations dt apart: rotvec(q1 q0^-1) / dt.
Eigen::Vector3d differenced(const Eigen::Quaterniond& q0, const Eigen::Quaterniond& q1, double dt) {
  return rotation_vector(q1 * q0.conjugate()) / dt;
}

// One-sided differenced angular velocities just before and just after time t.
std::pair<Eigen::Vector3d, Eigen::Vector3d> one_sided(const Spline& s, double t, double dt) {
  return {differenced(at(s, t - dt), at(s, t), dt), differenced(at(s, t), at(s, t + dt), dt)};
}

}  // namespace

TEST(quaternion_spline, interpolates_sign_continuous_keys) {
  std::mt19937 gen(11);
  for (int trial = 0; trial < 20; ++trial) {
    const Keys k = random_keys(gen, 2 + trial % 7);
    const Spline s(k.q, k.t);
    const Quaternions Q = at(s, k.t);
    for (int i = 0; i < k.q.rows(); ++i) {
      EXPECT_NEAR(std::abs(Q.row(i).dot(k.q.row(i))), 1.0, 1e-13);  // the same rotation
      EXPECT_LT((Q.row(i) - s.keys().row(i)).norm(), 1e-13);        // the stored sign
      if (i) EXPECT_GE(s.keys().row(i).dot(s.keys().row(i - 1)), 0.0);
    }
    // Dense samples never jump between q and -q.
    const Quaternions D = at(s, Eigen::VectorXd::LinSpaced(2000, k.t(0), k.t(k.t.size() - 1)));
    for (int n = 1; n < D.rows(); ++n) EXPECT_GT(D.row(n).dot(D.row(n - 1)), 0.99);
    for (int n = 0; n < D.rows(); ++n) EXPECT_NEAR(D.row(n).norm(), 1.0, 1e-13);
  }
}

TEST(quaternion_spline, angular_velocity_matches_central_differences) {
  std::mt19937 gen(12);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  const double dt = 1e-5;
  for (int trial = 0; trial < 20; ++trial) {
    const Keys k = random_keys(gen, 6);
    const Spline s(k.q, k.t);
    for (int n = 0; n < 50; ++n) {
      const double t = k.t(0) + dt + U(gen) * (k.t(5) - k.t(0) - 2 * dt);
      const Eigen::Vector3d want = differenced(at(s, t - dt), at(s, t + dt), 2 * dt);
      EXPECT_LT((omega(s, t) - want).norm(), 1e-6 * (1.0 + want.norm())) << "t " << t;
    }
  }
}

TEST(quaternion_spline, c1_at_keys) {
  std::mt19937 gen(13);
  const double dt = 1e-6;
  double piecewise_slerp_jump = 0.0;
  for (int trial = 0; trial < 20; ++trial) {
    const Keys k = random_keys(gen, 7);
    const Spline s(k.q, k.t);
    for (int i = 1; i + 1 < 7; ++i) {
      // Differenced from each side (no use of the closed form), then the closed form's two limits.
      const auto [left, right] = one_sided(s, k.t(i), dt);
      EXPECT_LT((left - right).norm(), 1e-4 * (1.0 + left.norm())) << "key " << i;
      EXPECT_LT((omega(s, k.t(i) - 1e-12) - omega(s, k.t(i))).norm(), 1e-9);
      EXPECT_LT((omega(s, k.t(i)) - left).norm(), 1e-4 * (1.0 + left.norm()));
      // The same measurement on piecewise slerp (C0 only) shows the jump it is there to catch.
      const Eigen::Quaterniond q = row_quaternion(s.keys(), i);
      const Eigen::Quaterniond before = row_quaternion(s.keys(), i - 1),
                               after = row_quaternion(s.keys(), i + 1);
      piecewise_slerp_jump =
          std::max(piecewise_slerp_jump, (rotation_vector(q * before.conjugate()) / (k.t(i) - k.t(i - 1)) -
                                          rotation_vector(after * q.conjugate()) / (k.t(i + 1) - k.t(i)))
                                             .norm());
    }
  }
  EXPECT_GT(piecewise_slerp_jump, 0.1);
}

TEST(quaternion_spline, key_tangents_are_catmull_rom_on_the_sphere) {
  // omega(t_i) = R(q_i) (rotvec(q_{i-1}^-1 q_i) + rotvec(q_i^-1 q_{i+1})) / (t_{i+1} - t_{i-1}).
  std::mt19937 gen(14);
  for (int trial = 0; trial < 20; ++trial) {
    const Keys k = random_keys(gen, 5);
    const Spline s(k.q, k.t);
    for (int i = 1; i + 1 < 5; ++i) {
      const Eigen::Quaterniond q = row_quaternion(s.keys(), i);
      const Eigen::Vector3d body = rotation_vector(row_quaternion(s.keys(), i - 1).conjugate() * q) +
                                   rotation_vector(q.conjugate() * row_quaternion(s.keys(), i + 1));
      const Eigen::Vector3d want = q * body / (k.t(i + 1) - k.t(i - 1));
      EXPECT_LT((omega(s, k.t(i)) - want).norm(), 1e-12 * (1.0 + want.norm()));
    }
  }
}

TEST(quaternion_spline, two_keys_is_slerp) {
  std::mt19937 gen(15);
  for (int trial = 0; trial < 50; ++trial) {
    const Keys k = random_keys(gen, 2, 3.1);
    const Spline s(k.q, k.t);
    const Eigen::VectorXd t = Eigen::VectorXd::LinSpaced(33, k.t(0), k.t(1));
    const Quaternions Q = at(s, t);
    const Eigen::Quaterniond a = row_quaternion(k.q, 0), b = row_quaternion(k.q, 1);
    for (int n = 0; n < t.size(); ++n) {
      const Eigen::Quaterniond want = a.slerp((t(n) - k.t(0)) / (k.t(1) - k.t(0)), b);  // Eigen's slerp
      EXPECT_LT((Q.row(n) - quaternion_row(want)).norm(), 1e-12);
    }
  }
}

TEST(quaternion_spline, uniform_rotation_for_any_key_times) {
  // Keys on one great circle at angles proportional to their (uneven) times:
  // q(t) = q0 exp(t c axis / 2) exactly, with constant omega = c R(q0) axis.
  std::mt19937 gen(16);
  for (int trial = 0; trial < 20; ++trial) {
    const Keys k = random_keys(gen, 6);
    const Eigen::Quaterniond q0 = random_quaternion(gen);
    const Eigen::Vector3d axis = random_unit_vector(gen);
    const double rate = 2.5 / 2.0;  // rad per unit time: at most 2.5 rad per gap of <= 2
    Quaternions q(6, 4);
    for (int i = 0; i < 6; ++i)
      q.row(i) = quaternion_row(q0 * Eigen::Quaterniond(Eigen::AngleAxisd(rate * k.t(i), axis)));
    const Spline s(q, k.t);
    const Eigen::VectorXd t = Eigen::VectorXd::LinSpaced(101, k.t(0), k.t(5));
    const Quaternions Q = at(s, t);
    for (int n = 0; n < t.size(); ++n) {
      const Eigen::Quaterniond want = q0 * Eigen::Quaterniond(Eigen::AngleAxisd(rate * t(n), axis));
      EXPECT_LT(std::min((Q.row(n) - quaternion_row(want)).norm(), (Q.row(n) + quaternion_row(want)).norm()),
                1e-12);
      EXPECT_LT((omega(s, t(n)) - rate * (q0 * axis)).norm(), 1e-12);
    }
  }
}

TEST(quaternion_spline, default_times_and_held_ends) {
  std::mt19937 gen(17);
  Keys k = random_keys(gen, 4);
  const Spline implicit(k.q, Eigen::VectorXd()), given(k.q, Eigen::VectorXd::LinSpaced(4, 0.0, 3.0));
  const Eigen::VectorXd t = Eigen::VectorXd::LinSpaced(50, -1.0, 4.0);
  EXPECT_EQ(at(implicit, t), at(given, t));
  EXPECT_EQ(implicit.times(), given.times());
  EXPECT_LT((at(implicit, -0.5).coeffs() - at(implicit, 0.0).coeffs()).norm(), 1e-15);
  EXPECT_LT((at(implicit, 3.5).coeffs() - at(implicit, 3.0).coeffs()).norm(), 1e-15);
  EXPECT_EQ(omega(implicit, -0.5), Eigen::Vector3d::Zero());
  EXPECT_EQ(omega(implicit, 3.5), Eigen::Vector3d::Zero());
}

TEST(quaternion_spline, float_agrees_with_double) {
  std::mt19937 gen(18);
  const Keys k = random_keys(gen, 8);
  using Q32 = QuaternionSpline<float>;
  const Q32 s32(k.q.cast<float>(), k.t.cast<float>());
  const Spline s64(k.q.cast<float>().cast<double>(), k.t.cast<float>().cast<double>());
  const Eigen::VectorXf t = Eigen::VectorXf::LinSpaced(500, float(k.t(0)), float(k.t(7)));
  Q32::Quaternions Q(500, 4);
  Q32::Vectors W(500, 3);
  s32.evaluate(t, Q);
  s32.angular_velocity(t, W);
  Spline::Vectors W64(500, 3);
  s64.angular_velocity(t.cast<double>(), W64);
  EXPECT_LT((Q.cast<double>() - at(s64, t.cast<double>())).cwiseAbs().maxCoeff(), 1e-5);
  EXPECT_LT((W.cast<double>() - W64).cwiseAbs().maxCoeff(), 1e-4);
}

TEST(quaternion_spline, rejects_bad_input) {
  std::mt19937 gen(19);
  const Keys k = random_keys(gen, 3);
  EXPECT_THROW(Spline(k.q.topRows(1), Eigen::VectorXd()), invalid_input);
  EXPECT_THROW(Spline(k.q, k.t.head(2)), invalid_input);
  Eigen::VectorXd repeated = k.t;
  repeated(2) = repeated(1);
  EXPECT_THROW(Spline(k.q, repeated), invalid_input);
  Quaternions scaled = k.q;
  scaled.row(1) *= 1.01;
  EXPECT_THROW(Spline(scaled, k.t), invalid_input);
  Quaternions nan = k.q;
  nan(2, 0) = NAN;
  EXPECT_THROW(Spline(nan, k.t), invalid_input);
  const Spline s(k.q, k.t);
  Quaternions Q(1, 4);
  EXPECT_THROW(s.evaluate(Eigen::VectorXd::Constant(1, NAN), Q), invalid_input);
}
