#include "marionette/math/euler_matrix.h"

#include <gtest/gtest.h>

#include "marionette/error.h"
#include "marionette/math/rotation_batch.h"
#include "rotation_testing.h"

using namespace marionette;
using namespace marionette::rotation_testing;

namespace {

Vec3<double> random_angles(double middle_limit) {
  return Vec3<double>(uniform(-pi, pi), uniform(-middle_limit, middle_limit), uniform(-pi, pi));
}

// Random angles with the order's middle angle in (-limit, limit), the others in (-pi, pi).
Vec3<double> random_angles_for(EulerOrder order, double middle_limit) {
  const EulerAxes a = euler_axes(order);
  Vec3<double> e;
  e(a.i) = uniform(-pi, pi);
  e(a.j) = uniform(-middle_limit, middle_limit);
  e(a.k) = uniform(-pi, pi);
  return e;
}

void expect_in_range(const Vec3<double>& e) {
  for (int m = 0; m < 3; ++m) {
    EXPECT_GT(e(m), -pi);
    EXPECT_LE(e(m), pi);
  }
}

}  // namespace

TEST(rotations_euler_matrix, matches_the_product_of_elementary_rotations) {
  for (EulerOrder order : all_orders())
    for (int n = 0; n < 500; ++n) {
      const Vec3<double> e = 2 * random_angles(pi);  // beyond (-pi, pi] too
      EXPECT_LT(max_abs_difference(euler_to_matrix(e, order), euler_product(e, order)), 1e-14)
          << euler_order_name(order);
      const Vec3<float> f = e.cast<float>();
      EXPECT_LT(max_abs_difference(euler_to_matrix(f, order), euler_product(f, order)), 2e-6f);
    }
}

TEST(rotations_euler_matrix, xyz_is_rz_ry_rx_written_out) {
  // Blender's XYZ: R = Rz Ry Rx, the closed form with c/s of x, y, z.
  const double x = 0.3, y = -1.1, z = 2.5;
  const double cx = std::cos(x), sx = std::sin(x), cy = std::cos(y), sy = std::sin(y), cz = std::cos(z),
               sz = std::sin(z);
  Mat3<double> expected;
  expected << cy * cz, sx * sy * cz - cx * sz, cx * sy * cz + sx * sz,
              cy * sz, sx * sy * sz + cx * cz, cx * sy * sz - sx * cz,
              -sy, sx * cy, cx * cy;
  EXPECT_LT(max_abs_difference(euler_to_matrix(Vec3<double>(x, y, z), EulerOrder::XYZ), expected), 1e-15);
}

TEST(rotations_euler_matrix, both_solutions_reproduce_random_rotations) {
  for (EulerOrder order : all_orders())
    for (int n = 0; n < 500; ++n) {
      const Mat3<double> R = random_rotation();
      const Vec3<double> first = matrix_to_euler(R, order);
      const Vec3<double> second = other_euler_solution(first, order);
      EXPECT_LT(max_abs_difference(euler_to_matrix(first, order), R), 1e-14);
      EXPECT_LT(max_abs_difference(euler_to_matrix(second, order), R), 1e-14);
      const int j = euler_axes(order).j;
      EXPECT_LE(std::abs(first(j)), pi / 2);
      EXPECT_GE(std::abs(second(j)), pi / 2);
      expect_in_range(first);
      expect_in_range(second);
    }
}

TEST(rotations_euler_matrix, recovers_the_angles_away_from_gimbal_lock) {
  for (EulerOrder order : all_orders())
    for (int n = 0; n < 500; ++n) {
      const Vec3<double> e = random_angles_for(order, pi / 2 - 1e-3);
      const Vec3<double> got = matrix_to_euler(euler_product(e, order), order);
      for (int m = 0; m < 3; ++m) EXPECT_LT(angle_distance(got(m), e(m)), 1e-11) << euler_order_name(order);
    }
}

TEST(rotations_euler_matrix, yxz_inverse_matches_the_course_notes) {
  // The notes' y-x-z example, R = Ry Rx Rz (Blender order ZXY):
  //   x = atan2(-r23, +-sqrt(1 - r23^2)), y = atan2(+-r13, +-r33), z = atan2(+-r21, +-r22).
  for (int n = 0; n < 200; ++n) {
    const Mat3<double> R = random_rotation();
    const double c = std::sqrt(1 - R(1, 2) * R(1, 2));
    const Vec3<double> first(std::atan2(-R(1, 2), c), std::atan2(R(0, 2), R(2, 2)), std::atan2(R(1, 0), R(1, 1)));
    const Vec3<double> second(std::atan2(-R(1, 2), -c), std::atan2(-R(0, 2), -R(2, 2)),
                              std::atan2(-R(1, 0), -R(1, 1)));
    const Vec3<double> got = matrix_to_euler(R, EulerOrder::ZXY);
    const Vec3<double> other = other_euler_solution(got, EulerOrder::ZXY);
    for (int m = 0; m < 3; ++m) {
      EXPECT_LT(angle_distance(got(m), first(m)), 1e-7);
      EXPECT_LT(angle_distance(other(m), second(m)), 1e-7);
    }
  }
}

TEST(rotations_euler_matrix, gimbal_lock_exactly) {
  // Middle angle exactly +-90 degrees: R_j built with cos = 0, sin = +-1.
  for (EulerOrder order : all_orders())
    for (double sign : {1.0, -1.0})
      for (int n = 0; n < 100; ++n) {
        const EulerAxes a = euler_axes(order);
        const Vec3<double> e = random_angles(pi);
        Mat3<double> Rj = elementary_rotation<double>(a.j, 0);
        const int p = (a.j + 1) % 3, q = (a.j + 2) % 3;  // rotation plane of axis j, right-handed
        Rj(p, p) = Rj(q, q) = 0;
        Rj(q, p) = sign;
        Rj(p, q) = -sign;
        const Mat3<double> R = elementary_rotation<double>(a.k, e(a.k)) * Rj * elementary_rotation<double>(a.i, e(a.i));
        const Vec3<double> got = matrix_to_euler(R, order);
        EXPECT_EQ(got(a.k), 0.0) << "the last angle is set to 0, as mathutils does";
        EXPECT_NEAR(got(a.j), sign * pi / 2, 1e-15);
        EXPECT_LT(max_abs_difference(euler_to_matrix(got, order), R), 1e-14);
        EXPECT_LT(max_abs_difference(euler_to_matrix(other_euler_solution(got, order), order), R), 1e-14);
        expect_in_range(got);
      }
}

TEST(rotations_euler_matrix, near_gimbal_lock_reproduces_the_matrix) {
  for (EulerOrder order : all_orders())
    for (double delta : {1e-6, 1e-7, 3e-8, 1e-9, 1e-12, 1e-15, 0.0})
      for (double side : {1.0, -1.0})
        for (int n = 0; n < 20; ++n) {
          Vec3<double> e = random_angles_for(order, pi);
          const int j = euler_axes(order).j;
          e(j) = side * (pi / 2 - delta);
          const Mat3<double> R = euler_product(e, order);
          for (const Vec3<double>& got : {matrix_to_euler(R, order),
                                          other_euler_solution(matrix_to_euler(R, order), order)})
            EXPECT_LT(max_abs_difference(euler_to_matrix(got, order), R), 1e-14)
                << euler_order_name(order) << " delta " << delta;
          // float32 takes |cos e_j| < 16 eps as locked, as mathutils does: e_k = 0 then
          // costs up to |cos e_j| ~ 2e-6.
          const Mat3<float> Rf = R.cast<float>();
          EXPECT_LT(max_abs_difference(euler_to_matrix(matrix_to_euler(Rf, order), order), Rf), 4e-6f);
        }
}

TEST(rotations_euler_matrix, compatible_stays_near_previous) {
  for (EulerOrder order : all_orders())
    for (int n = 0; n < 300; ++n) {
      // Previous angles anywhere (turns included), the new rotation a small step away.
      const Vec3<double> previous = random_angles_for(order, 1.4) + 2 * pi * Vec3<double>(
          std::round(uniform(-3, 3)), std::round(uniform(-3, 3)), std::round(uniform(-3, 3)));
      const Vec3<double> step(uniform(-0.05, 0.05), uniform(-0.05, 0.05), uniform(-0.05, 0.05));
      const Mat3<double> R = euler_product<double>(previous + step, order);
      const Vec3<double> got = matrix_to_euler_compatible(R, order, previous);
      EXPECT_LT((got - (previous + step)).cwiseAbs().maxCoeff(), 1e-9) << euler_order_name(order);
    }
}

TEST(rotations_euler_matrix, compatible_with_zero_is_the_smaller_solution) {
  // mathutils' Matrix.to_euler(order): the solution with the smaller sum |angle|.
  for (EulerOrder order : all_orders())
    for (int n = 0; n < 300; ++n) {
      const Mat3<double> R = random_rotation();
      const Vec3<double> first = matrix_to_euler(R, order), second = other_euler_solution(first, order);
      const Vec3<double> smaller = first.cwiseAbs().sum() <= second.cwiseAbs().sum() ? first : second;
      EXPECT_LT((matrix_to_euler_compatible(R, order, Vec3<double>::Zero()) - smaller).cwiseAbs().maxCoeff(), 1e-15);
    }
}

TEST(rotations_euler_matrix, compatible_keeps_the_last_angle_at_gimbal_lock) {
  const Vec3<double> previous(0.4, 1.2, -0.7);  // XYZ: the last axis is Z
  const Mat3<double> R = euler_product<double>(Vec3<double>(1.0, pi / 2, -0.7), EulerOrder::XYZ);
  const Vec3<double> got = matrix_to_euler_compatible(R, EulerOrder::XYZ, previous);
  EXPECT_NEAR(got(2), -0.7, 1e-12);
  EXPECT_NEAR(got(0), 1.0, 1e-7);
  EXPECT_LT(max_abs_difference(euler_to_matrix(got, EulerOrder::XYZ), R), 1e-14);
}

TEST(rotations_euler_matrix, sequential_track_has_no_jumps) {
  // A smooth track through +-pi and through the lock of the middle angle.
  const int count = 2000;
  for (EulerOrder order : all_orders()) {
    std::vector<Mat3<double>> matrices;
    std::vector<Vec3<double>> truth;
    for (int n = 0; n < count; ++n) {
      const double t = double(n) / count;
      truth.emplace_back(4 * pi * t, 0.5 * std::sin(6 * t), -3 * pi * t);
      matrices.push_back(euler_product(truth.back(), order));
    }
    const RotationRows<double> R = matrix_rows(matrices);
    RotationRows<double> previous(1, 3);
    previous << truth[0].transpose();
    RotationRows<double> angles(count, 3);
    matrix_to_euler_compatible<double>(R, order, previous, true, angles);
    for (int n = 0; n < count; ++n) {
      const Vec3<double> got = angles.row(n).transpose();
      EXPECT_LT(max_abs_difference(euler_to_matrix(got, order), matrices[n]), 1e-13);
      // Exactly at the lock only e_i -+ e_k is defined; everywhere else the track is recovered.
      if (std::abs(std::cos(truth[n](euler_axes(order).j))) > 1e-9)
        EXPECT_LT((got - truth[n]).cwiseAbs().maxCoeff(), 1e-9) << euler_order_name(order) << " frame " << n;
    }
  }
}

TEST(rotations_euler_matrix, batches_match_the_single_item_functions) {
  const int count = int(rotation_parallel_threshold) + 1000;  // runs in parallel
  for (EulerOrder order : {EulerOrder::XYZ, EulerOrder::ZYX}) {
    RotationRows<double> angles(count, 3);
    for (int n = 0; n < count; ++n) angles.row(n) = 2 * random_angles(pi).transpose();
    RotationRows<double> R(count, 9);
    euler_to_matrix<double>(angles, order, R);
    RotationRows<double> both(count, 6), first(count, 3), second(count, 3);
    matrix_to_euler<double>(R, order, EulerSolution::both, both);
    matrix_to_euler<double>(R, order, EulerSolution::first, first);
    matrix_to_euler<double>(R, order, EulerSolution::second, second);
    // The batch runs its trigonometry vectorised (rotation_trig.h): equal to a few ulp.
    for (int n = 0; n < count; n += 97) {
      const Vec3<double> e = angles.row(n).transpose();
      EXPECT_LT(max_abs_difference(matrix_of_row(R, n), euler_to_matrix(e, order)), 1e-15);
      const Vec3<double> f = matrix_to_euler(matrix_of_row(R, n), order);
      const Vec3<double> g = other_euler_solution(f, order);
      for (int m = 0; m < 3; ++m) {
        EXPECT_LT(angle_distance(first(n, m), f(m)), 2e-15);
        EXPECT_LT(angle_distance(second(n, m), g(m)), 2e-15);
      }
      EXPECT_EQ(both.row(n).head<3>(), first.row(n));
      EXPECT_EQ(both.row(n).tail<3>(), second.row(n));
    }
  }
  // float32 batches carry the angles in double through the trigonometry
  RotationRows<float> anglesf = RotationRows<double>::Random(5000, 3).cast<float>() * 3, Rf(5000, 9), back(5000, 3);
  euler_to_matrix<float>(anglesf, EulerOrder::YXZ, Rf);
  matrix_to_euler<float>(Rf, EulerOrder::YXZ, EulerSolution::first, back);
  for (int n = 0; n < 5000; n += 7) {
    const Vec3<float> e = anglesf.row(n).transpose();
    EXPECT_LT(max_abs_difference(matrix_of_row(Rf, n), euler_to_matrix(e, EulerOrder::YXZ)), 2e-7);
    EXPECT_LT(max_abs_difference(euler_to_matrix(Vec3<float>(back.row(n).transpose()), EulerOrder::YXZ),
                                 matrix_of_row(Rf, n)), 2e-6);
  }
}

TEST(rotations_euler_matrix, batches_reject_bad_input) {
  const Eigen::Index big = rotation_parallel_threshold + 5000;  // runs in parallel
  RotationRows<double> angles = RotationRows<double>::Zero(big, 3), R(big, 9), out(big, 3);
  angles(big - 4000, 1) = std::nan("");  // two bad items: the first is reported
  angles(big - 1000, 0) = INFINITY;
  try {
    euler_to_matrix<double>(angles, EulerOrder::XYZ, R);
    FAIL() << "NaN angles accepted";
  } catch (const invalid_input& e) {
    EXPECT_NE(std::string(e.what()).find("angles[" + std::to_string(big - 4000) + "]"), std::string::npos) << e.what();
  }
  angles.setZero();
  euler_to_matrix<double>(angles, EulerOrder::XYZ, R);
  R(7, 0) = -1;  // a reflection
  EXPECT_THROW(matrix_to_euler<double>(R, EulerOrder::XYZ, EulerSolution::first, out), invalid_input);
  R(7, 0) = 1 + 1e-3;  // not orthonormal
  EXPECT_THROW(matrix_to_euler<double>(R, EulerOrder::XYZ, EulerSolution::first, out), invalid_input);
  R(7, 0) = 1 + 1e-6;  // within the float64 tolerance
  EXPECT_NO_THROW(matrix_to_euler<double>(R, EulerOrder::XYZ, EulerSolution::first, out));
  RotationRows<double> wrong(big, 4);
  EXPECT_THROW(matrix_to_euler<double>(R, EulerOrder::XYZ, EulerSolution::both, out), invalid_input);
  EXPECT_THROW(euler_to_matrix<double>(angles, EulerOrder::XYZ, wrong), invalid_input);
  RotationRows<double> previous = RotationRows<double>::Zero(2, 3);
  EXPECT_THROW(matrix_to_euler_compatible<double>(R, EulerOrder::XYZ, previous, false, out), invalid_input);
  EXPECT_THROW(matrix_to_euler_compatible<double>(R, EulerOrder::XYZ, previous, true, out), invalid_input);
}
