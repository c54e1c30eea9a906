#pragma once
// Private helpers of the curve sources: input checks, knot access, segment
// lookup, a parallel loop and a tridiagonal solve.
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "marionette/error.h"
#include "marionette/math/curve_types.h"
#include "marionette/parallel.h"

namespace marionette::curve_detail {

using Eigen::Index;

// #rows by d points: at least `min_rows` rows, at least one column, all finite.
template <typename Derived>
void require_points(const Eigen::MatrixBase<Derived>& points, Index min_rows, const char* what) {
  require(points.cols() >= 1, std::string(what) + ": points need at least one coordinate");
  require(points.rows() >= min_rows, std::string(what) + ": needs at least " + std::to_string(min_rows) +
                                         " point(s), got " + std::to_string(points.rows()));
  require(points.allFinite(), std::string(what) + ": points contain NaN or infinite values");
}

inline void require_degree(int degree, int min_degree, const char* what) {
  require(degree >= min_degree && degree <= bezier_max_degree,
          std::string(what) + ": degree " + std::to_string(degree) + " outside " + std::to_string(min_degree) +
              ".." + std::to_string(bezier_max_degree));
}

// `knots` is empty (uniform 0..count-1) or #count finite, strictly increasing values.
template <typename Derived>
void require_knots(const Eigen::MatrixBase<Derived>& knots, Index count, const char* what) {
  if (knots.size() == 0) return;
  require(knots.size() == count, std::string(what) + ": expected " + std::to_string(count) + " knots, got " +
                                     std::to_string(knots.size()));
  require(knots.allFinite(), std::string(what) + ": knots contain NaN or infinite values");
  for (Index i = 0; i + 1 < count; ++i)
    require(knots[i] < knots[i + 1], std::string(what) + ": knots must be strictly increasing (knot " +
                                         std::to_string(i + 1) + " is not above knot " + std::to_string(i) + ")");
}

// Knot i, uniform when `knots` is empty.
template <typename Derived>
double knot(const Eigen::MatrixBase<Derived>& knots, Index i) {
  return knots.size() ? static_cast<double>(knots[i]) : static_cast<double>(i);
}

// Output of fixed size.
template <typename Derived>
void require_output(const Eigen::MatrixBase<Derived>& out, Index rows, Index cols, const char* what) {
  require(out.rows() == rows && out.cols() == cols,
          std::string(what) + ": output must be " + std::to_string(rows) + " by " + std::to_string(cols));
}

// A d-vector (end tangent) of the right size, finite.
template <typename Derived>
void require_vector(const Eigen::MatrixBase<Derived>& v, Index d, const char* what) {
  require(v.size() == d, std::string(what) + ": expected a vector of " + std::to_string(d) + " values, got " +
                             std::to_string(v.size()));
  require(v.allFinite(), std::string(what) + ": contains NaN or infinite values");
}

// The segment (0..segments-1) whose interval [t_s, t_(s+1)) holds t, the last
// one holding the last knot. `knots` empty: t_s = s.
template <typename T>
Index segment_of(const T* knots, Index segments, T t) {
  Index s;
  if (knots)
    s = static_cast<Index>(std::upper_bound(knots, knots + segments + 1, t) - knots) - 1;
  else
    s = static_cast<Index>(std::floor(t));
  return std::clamp<Index>(s, 0, segments - 1);
}

// out[:] = sum_j w[j] * P.row(r0 + j), j < count: one point of a Bernstein sum.
template <typename T>
inline void blend(const T* w, Index count, const Eigen::Ref<const CurveRows<T>>& P, Index r0, T* out) {
  const Index d = P.cols();
  for (Index c = 0; c < d; ++c) out[c] = T(0);
  for (Index j = 0; j < count; ++j) {
    const T* row = P.data() + (r0 + j) * P.outerStride();
    for (Index c = 0; c < d; ++c) out[c] += w[j] * row[c];
  }
}

// Run body(i) for i in [0, n), on several cores when n is large enough to pay.
template <typename F>
void parallel_for(Index n, F&& body) {
  marionette::parallel_for(n, 65536, body);
}

// Solves the tridiagonal system a_i x_(i-1) + b_i x_i + c_i x_(i+1) = r_i
// (rows of r; a_0 and c_(n-1) unused) in place by the Thomas algorithm. No
// pivoting: callers pass strictly diagonally dominant systems.
inline void solve_tridiagonal(const std::vector<double>& a, std::vector<double> b, const std::vector<double>& c,
                              CurveRows<double>& r) {
  const Index n = r.rows();
  for (Index i = 1; i < n; ++i) {
    const double w = a[i] / b[i - 1];
    b[i] -= w * c[i - 1];
    r.row(i) -= w * r.row(i - 1);
  }
  r.row(n - 1) /= b[n - 1];
  for (Index i = n - 2; i >= 0; --i) r.row(i) = (r.row(i) - c[i] * r.row(i + 1)) / b[i];
}

}  // namespace marionette::curve_detail
