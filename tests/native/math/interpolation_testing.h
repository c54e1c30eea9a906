#pragma once
// Helpers shared by the slerp, quaternion spline and patch tests.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <random>

namespace marionette::testing {

using Quaternions = Eigen::Matrix<double, Eigen::Dynamic, 4, Eigen::RowMajor>;
using Points = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;
using Params = Eigen::Matrix<double, Eigen::Dynamic, 2, Eigen::RowMajor>;

// Uniformly distributed unit quaternion (normalised Gaussian 4-vector).
inline Eigen::Quaterniond random_quaternion(std::mt19937& gen) {
  std::normal_distribution<double> g;
  Eigen::Vector4d v(g(gen), g(gen), g(gen), g(gen));
  v.normalize();
  return Eigen::Quaterniond(v(0), v(1), v(2), v(3));
}

inline Eigen::Vector3d random_unit_vector(std::mt19937& gen) {
  std::normal_distribution<double> g;
  return Eigen::Vector3d(g(gen), g(gen), g(gen)).normalized();
}

inline Eigen::Quaterniond row_quaternion(const Eigen::Ref<const Quaternions>& Q, Eigen::Index i) {
  return Eigen::Quaterniond(Q(i, 0), Q(i, 1), Q(i, 2), Q(i, 3));
}

inline Eigen::RowVector4d quaternion_row(const Eigen::Quaterniond& q) {
  return Eigen::RowVector4d(q.w(), q.x(), q.y(), q.z());
}

// Rotation vector (angle * axis, angle in [0, pi]) of the rotation q.
inline Eigen::Vector3d rotation_vector(const Eigen::Quaterniond& q) {
  const Eigen::AngleAxisd aa(q);
  return aa.angle() * aa.axis();
}

// Uniform parameters in [lo, hi]^2.
inline Params random_params(std::mt19937& gen, Eigen::Index count, double lo = 0.0, double hi = 1.0) {
  std::uniform_real_distribution<double> U(lo, hi);
  Params uv(count, 2);
  for (Eigen::Index i = 0; i < count; ++i) uv.row(i) << U(gen), U(gen);
  return uv;
}

inline Points random_points(std::mt19937& gen, Eigen::Index count) {
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  Points p(count, 3);
  for (Eigen::Index i = 0; i < count; ++i) p.row(i) << U(gen), U(gen), U(gen);
  return p;
}

}  // namespace marionette::testing
