#include "marionette/math/quaternion.h"

#include <gtest/gtest.h>

#include "marionette/error.h"
#include "marionette/math/quat_matrix.h"
#include "marionette/math/rotation_batch.h"
#include "rotation_testing.h"

using namespace marionette;
using namespace marionette::rotation_testing;

namespace {
Eigen::Quaterniond eigen_quat(const Quat<double>& q) { return Eigen::Quaterniond(q(0), q(1), q(2), q(3)); }
Quat<double> random_quat() { return random_unit_quat() * uniform(0.2, 3); }
}  // namespace

TEST(rotations_quaternion, product_matches_eigen_and_composes_rotations) {
  for (int n = 0; n < 1000; ++n) {
    const Quat<double> a = random_quat(), b = random_quat();
    const Quat<double> ab = quat_multiply(a, b);
    const Eigen::Quaterniond e = eigen_quat(a) * eigen_quat(b);
    EXPECT_LT((ab - Quat<double>(e.w(), e.x(), e.y(), e.z())).cwiseAbs().maxCoeff(), 1e-14);
    EXPECT_NEAR(ab.norm(), a.norm() * b.norm(), 1e-14);
    const Quat<double> ua = a.normalized(), ub = b.normalized();
    EXPECT_LT(max_abs_difference(quat_to_matrix(quat_multiply(ua, ub)), Mat3<double>(quat_to_matrix(ua) * quat_to_matrix(ub))),
              1e-14);
    const Quat<double> c = random_quat();
    EXPECT_LT((quat_multiply(quat_multiply(a, b), c) - quat_multiply(a, quat_multiply(b, c))).cwiseAbs().maxCoeff(), 1e-13);
  }
}

TEST(rotations_quaternion, conjugate_inverse_normalize) {
  const Quat<double> one(1, 0, 0, 0);
  for (int n = 0; n < 1000; ++n) {
    const Quat<double> q = random_quat();
    EXPECT_LT((quat_multiply(q, quat_inverse(q)) - one).cwiseAbs().maxCoeff(), 1e-14);
    EXPECT_LT((quat_multiply(quat_inverse(q), q) - one).cwiseAbs().maxCoeff(), 1e-14);
    EXPECT_LT((quat_conjugate(q) - Quat<double>(q(0), -q(1), -q(2), -q(3))).cwiseAbs().maxCoeff(), 0.0 + 1e-300);
    const Quat<double> u = quat_normalize(q);
    EXPECT_NEAR(u.norm(), 1.0, 1e-14);
    EXPECT_NEAR(u.dot(q), q.norm(), 1e-14);
    EXPECT_LT((quat_inverse(u) - quat_conjugate(u)).cwiseAbs().maxCoeff(), 1e-14);
  }
}

TEST(rotations_quaternion, rotate_is_q_v_q_conjugate_and_matches_the_matrix) {
  for (int n = 0; n < 1000; ++n) {
    const Quat<double> q = random_unit_quat();
    const Vec3<double> v(uniform(-5, 5), uniform(-5, 5), uniform(-5, 5));
    const Vec3<double> got = quat_rotate(q, v);
    const Quat<double> qvq = quat_multiply(quat_multiply(q, Quat<double>(0, v(0), v(1), v(2))), quat_conjugate(q));
    EXPECT_LT((got - qvq.tail<3>()).cwiseAbs().maxCoeff(), 1e-14);
    EXPECT_NEAR(qvq(0), 0.0, 1e-14);
    EXPECT_LT((got - eigen_quat(q).toRotationMatrix() * v).cwiseAbs().maxCoeff(), 1e-14);
    EXPECT_NEAR(got.norm(), v.norm(), 1e-14);
  }
}

TEST(rotations_quaternion, batches_broadcast_and_reject) {
  const int count = int(rotation_parallel_threshold) + 5000;  // runs in parallel
  RotationRows<double> a(count, 4), b(1, 4), out(count, 4);
  for (int n = 0; n < count; ++n) a.row(n) = random_unit_quat().transpose();
  b.row(0) = random_unit_quat().transpose();
  quat_multiply<double>(a, b, out);
  for (int n = 0; n < count; n += 103)
    EXPECT_EQ(Quat<double>(out.row(n).transpose()),
              quat_multiply(Quat<double>(a.row(n).transpose()), Quat<double>(b.row(0).transpose())));
  quat_multiply<double>(b, a, out);  // single item first
  EXPECT_EQ(Quat<double>(out.row(5).transpose()),
            quat_multiply(Quat<double>(b.row(0).transpose()), Quat<double>(a.row(5).transpose())));

  RotationRows<double> v(1, 3), rotated(count, 3);
  v << 1, 2, 3;
  quat_rotate<double>(a, v, rotated);
  EXPECT_EQ(Vec3<double>(rotated.row(7).transpose()), quat_rotate(Quat<double>(a.row(7).transpose()), Vec3<double>(1, 2, 3)));

  quat_conjugate<double>(a, out);
  EXPECT_EQ(out(3, 1), -a(3, 1));
  quat_inverse<double>(a, out);
  quat_normalize<double>(a, out);

  RotationRows<double> wrong(2, 4);
  EXPECT_THROW(quat_multiply<double>(a, wrong, out), invalid_input);  // count and 2 do not combine
  a.row(count - 77) *= 3;
  quat_multiply<double>(a, b, out);  // any length is fine
  try {
    quat_rotate<double>(a, v, rotated);
    FAIL() << "a non-unit quaternion rotated a vector";
  } catch (const invalid_input& e) {
    EXPECT_NE(std::string(e.what()).find("quaternion[" + std::to_string(count - 77) + "]"), std::string::npos) << e.what();
  }
  a.row(5).setZero();
  EXPECT_THROW(quat_inverse<double>(a, out), invalid_input);
  EXPECT_THROW(quat_normalize<double>(a, out), invalid_input);
  v(0, 2) = std::nan("");
  EXPECT_THROW(quat_rotate<double>(b, v, rotated.topRows(1)), invalid_input);
}
