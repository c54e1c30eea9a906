#pragma once
// Random inputs shared by the curve tests (tests/native/math/<curve header>.cpp).
#include <Eigen/Core>
#include <random>

#include "marionette/math/bezier.h"
#include "marionette/math/curve_types.h"

namespace marionette::curve_testing {

inline std::mt19937_64& rng() {
  static std::mt19937_64 engine(20261213);
  return engine;
}

inline double uniform(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng()); }

inline int uniform_int(int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng()); }

// rows by d points with coordinates in [-scale, scale].
inline CurveRows<double> random_points(Eigen::Index rows, Eigen::Index d, double scale = 1.0) {
  CurveRows<double> p(rows, d);
  for (Eigen::Index i = 0; i < p.size(); ++i) p.data()[i] = uniform(-scale, scale);
  return p;
}

// count strictly increasing knots starting in [-1, 1] with spacings in [0.1, 3]
// (uneven on purpose: a factor 30 between neighbours is possible).
inline CurveVector<double> random_knots(Eigen::Index count) {
  CurveVector<double> t(count);
  t[0] = uniform(-1, 1);
  for (Eigen::Index i = 1; i < count; ++i) t[i] = t[i - 1] + uniform(0.1, 3.0);
  return t;
}

// n values in [lo, hi] including both ends.
inline CurveVector<double> samples(Eigen::Index n, double lo, double hi) {
  CurveVector<double> u(n);
  for (Eigen::Index i = 0; i < n; ++i) u[i] = i == 0 ? lo : (i == n - 1 ? hi : uniform(lo, hi));
  return u;
}

// The Bezier curve with control points p at parameters u (Bernstein evaluation).
inline CurveRows<double> bezier_at(const CurveRows<double>& p, const CurveVector<double>& u) {
  CurveRows<double> v(u.size(), p.cols());
  bezier<double>(p, u, v);
  return v;
}

// Knot spacing t_(i+1) - t_i, 1 for uniform (empty) knots.
inline double spacing(const CurveVector<double>& knots, Eigen::Index i) {
  return knots.size() ? knots[i + 1] - knots[i] : 1.0;
}

// d^k f/dt^k (k = 0, 1, 2) at the start (at_end false) or end of cubic Bezier
// segment i (rows 4i..4i+3 of `seg`) spanning a knot interval of length h, from
// the end-derivative formulas n (b1 - b0), n (n - 1) (b2 - 2 b1 + b0).
inline Eigen::RowVectorXd segment_end(const CurveRows<double>& seg, Eigen::Index i, double h, int k, bool at_end) {
  const auto b = [&](int j) { return seg.row(4 * i + (at_end ? 3 - j : j)); };
  const double sign = at_end ? -1.0 : 1.0;  // reversing the segment flips odd derivatives
  if (k == 0) return b(0);
  if (k == 1) return sign * 3.0 * (b(1) - b(0)) / h;
  return 6.0 * (b(2) - 2.0 * b(1) + b(0)) / (h * h);
}

}  // namespace marionette::curve_testing
