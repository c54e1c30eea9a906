#pragma once
// A test and benchmark rig without GoogleTest (bench/native/ik.cpp includes it too).
#include <Eigen/Geometry>

#include <cmath>

#include "marionette/ik/chain.h"

namespace marionette::ik_testing {

namespace ik = marionette::ik;

// A connected chain of n bones of total length `length` up +Z whose heading swings by
// 0.15 sin(1.7 i) from bone to bone (the add-on benchmark's rig, bench/bench_ik.py): nearly
// straight, so targets near its rest pose sit close to the singular direction.
inline ik::Chain<double> curved_chain(int n, double length) {
  ik::MatrixRows<double> frames(n, 16);
  Eigen::Vector3d head = Eigen::Vector3d::Zero();
  for (int i = 0; i < n; ++i) {
    const double h = 0.15 * std::sin(1.7 * (i + 1));
    const Eigen::Vector3d y = Eigen::Vector3d(std::sin(h), 0.3 * std::sin(h), std::cos(h)).normalized();
    Eigen::Matrix4d M = Eigen::Matrix4d::Identity();
    M.topLeftCorner<3, 3>() = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitY(), y).toRotationMatrix();
    M.topRightCorner<3, 1>() = head;
    Eigen::Map<Eigen::Matrix<double, 4, 4, Eigen::RowMajor>>(frames.row(i).data()) = M;
    head += y * (length / n);
  }
  return ik::chain_from_rest_frames<double>(frames, ik::Vector<double>::Constant(n, length / n));
}

}  // namespace marionette::ik_testing
