#pragma once
// Shared helpers for the blendshape suites: random meshes and sparse targets.
#include <Eigen/Core>
#include <random>

#include "marionette/blendshape/sparse_deltas.h"

namespace blendshape_testing {

using marionette::Rows3;

template <typename T>
Rows3<T> random_rows(std::mt19937& gen, Eigen::Index n, double scale = 1.0) {
  std::uniform_real_distribution<double> u(-scale, scale);
  Rows3<T> R(n, 3);
  for (Eigen::Index i = 0; i < n; ++i)
    for (int c = 0; c < 3; ++c) R(i, c) = static_cast<T>(u(gen));
  return R;
}

// `base` with a random `fraction` of its rows moved by up to `scale`.
template <typename T>
Rows3<T> moved_rows(std::mt19937& gen, const Rows3<T>& base, double fraction, double scale = 0.5) {
  std::uniform_real_distribution<double> u(0, 1);
  Rows3<T> R = base;
  const Rows3<T> d = random_rows<T>(gen, base.rows(), scale);
  for (Eigen::Index i = 0; i < base.rows(); ++i)
    if (u(gen) < fraction) R.row(i) += d.row(i);
  return R;
}

using Scalars = ::testing::Types<float, double>;

}  // namespace blendshape_testing
