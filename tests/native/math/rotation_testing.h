#pragma once
// Shared by the rotation tests: random rotations and the closed forms they are
// checked against (elementary rotations, which the Euler formulas must compose).
#include <Eigen/Core>
#include <Eigen/Geometry>

#include <random>
#include <vector>

#include "marionette/math/euler_order.h"
#include "marionette/math/rotation_types.h"

namespace marionette::rotation_testing {

constexpr double pi = 3.14159265358979323846;

inline std::mt19937& rng() {
  static std::mt19937 generator(20261213);
  return generator;
}

inline double uniform(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng()); }

// Uniformly distributed rotations: normalised 4D Gaussians.
template <typename T = double>
Quat<T> random_unit_quat() {
  std::normal_distribution<double> normal;
  Eigen::Vector4d q;
  for (int m = 0; m < 4; ++m) q(m) = normal(rng());
  return q.normalized().cast<T>();
}

template <typename T = double>
Vec3<T> random_unit_vector() {
  return random_unit_quat<double>().tail<3>().normalized().cast<T>();
}

template <typename T = double>
Mat3<T> random_rotation() {
  const Quat<double> q = random_unit_quat<double>();
  return Eigen::Quaterniond(q(0), q(1), q(2), q(3)).toRotationMatrix().cast<T>();
}

// The rotation by `angle` about coordinate axis 0, 1 or 2, written out.
template <typename T = double>
Mat3<T> elementary_rotation(int axis, T angle) {
  const T c = std::cos(angle), s = std::sin(angle);
  Mat3<T> R;
  if (axis == 0) R << 1, 0, 0, 0, c, -s, 0, s, c;
  else if (axis == 1) R << c, 0, s, 0, 1, 0, -s, 0, c;
  else R << c, -s, 0, s, c, 0, 0, 0, 1;
  return R;
}

// R_k R_j R_i for the order's axes (i, j, k): the definition of the Euler order.
template <typename T = double>
Mat3<T> euler_product(const Vec3<T>& angles, EulerOrder order) {
  const EulerAxes a = euler_axes(order);
  return elementary_rotation<T>(a.k, angles(a.k)) * elementary_rotation<T>(a.j, angles(a.j)) *
         elementary_rotation<T>(a.i, angles(a.i));
}

inline const std::vector<EulerOrder>& all_orders() {
  static const std::vector<EulerOrder> orders = {EulerOrder::XYZ, EulerOrder::XZY, EulerOrder::YXZ,
                                                 EulerOrder::YZX, EulerOrder::ZXY, EulerOrder::ZYX};
  return orders;
}

// Matrices stacked as #N by 9 rows (row-major 3x3 each), as the batch kernels take them.
template <typename T>
RotationRows<T> matrix_rows(const std::vector<Mat3<T>>& matrices) {
  RotationRows<T> rows(matrices.size(), 9);
  for (size_t n = 0; n < matrices.size(); ++n)
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) rows(n, 3 * r + c) = matrices[n](r, c);
  return rows;
}

template <typename T>
Mat3<T> matrix_of_row(const RotationRows<T>& rows, Eigen::Index n) {
  Mat3<T> R;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) R(r, c) = rows(n, 3 * r + c);
  return R;
}

template <typename A, typename B>
double max_abs_difference(const Eigen::MatrixBase<A>& a, const Eigen::MatrixBase<B>& b) {
  return double((a - b).cwiseAbs().maxCoeff());
}

// Angles equal modulo 2 pi.
inline double angle_distance(double a, double b) { return std::abs(std::remainder(a - b, 2 * pi)); }

}  // namespace marionette::rotation_testing
