#pragma once
// One joint's local transform on one frame, by take.h's formula: the pieces the
// forward kinematics and the BVH writer share.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>

#include "marionette/mocap/take.h"

namespace marionette::mocap_detail {

constexpr double kDegree = 3.14159265358979323846 / 180.0;

inline bool is_rotation(channel c) { return c >= channel::x_rotation; }
inline int channel_axis(channel c) { return int(c) % 3; }

// R_j: the product of the joint's rotation channels in file order (a quaternion,
// each factor (cos a/2, sin a/2 e_axis), so it varies continuously with the angles).
inline Eigen::Quaterniond channel_rotation(const take& t, int j, const double* row) {
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  const double* v = row + t.channel_start[j];
  for (channel c : t.channels[j]) {
    const double a = *v++;
    if (!is_rotation(c)) continue;
    const double h = 0.5 * a * kDegree;
    Eigen::Quaterniond r(std::cos(h), 0, 0, 0);
    r.coeffs()[channel_axis(c)] = std::sin(h);  // coeffs() is (x, y, z, w)
    q = q * r;
  }
  return q;
}

inline Eigen::Quaterniond joint_axis(const take& t, int j) {
  return Eigen::Quaterniond(t.axes(j, 0), t.axes(j, 1), t.axes(j, 2), t.axes(j, 3)).normalized();
}

inline bool is_identity_axis(const take& t, int j) {
  return t.axes(j, 0) == 1 && t.axes(j, 1) == 0 && t.axes(j, 2) == 0 && t.axes(j, 3) == 0;
}

// C_j R_j C_j^-1.
inline Eigen::Quaterniond local_rotation(const take& t, int j, const double* row) {
  const Eigen::Quaterniond r = channel_rotation(t, j, row);
  if (is_identity_axis(t, j)) return r;
  const Eigen::Quaterniond c = joint_axis(t, j);
  return c * r * c.conjugate();
}

inline bool has_position(const take& t, int j) {
  for (channel c : t.channels[j])
    if (!is_rotation(c)) return true;
  return false;
}

// t_j: the OFFSET, or the position channels' values (a missing axis reads 0).
inline Eigen::Vector3d local_translation(const take& t, int j, const double* row) {
  if (!has_position(t, j)) return t.offsets.row(j).transpose();
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  const double* v = row + t.channel_start[j];
  for (channel c : t.channels[j]) {
    const double a = *v++;
    if (!is_rotation(c)) p(channel_axis(c)) = a;
  }
  return p;
}

}  // namespace marionette::mocap_detail
