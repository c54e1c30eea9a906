#include "marionette/motion/fcurve_evaluate.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "marionette/error.h"
#include "marionette/parallel.h"

namespace marionette {

namespace {

using Keys = Eigen::Matrix<double, Eigen::Dynamic, 2, Eigen::RowMajor>;
using KeysRef = Eigen::Ref<const Keys>;
using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
constexpr double kExact = 1e-4;  // Blender's binary search threshold: a time this near a key is on it

struct Sample {
  double value, slope;
};

double cubic(double p0, double p1, double p2, double p3, double u) {
  const double v = 1 - u;
  return v * v * v * p0 + 3 * v * v * u * p1 + 3 * v * u * u * p2 + u * u * u * p3;
}

double cubic_derivative(double p0, double p1, double p2, double p3, double u) {
  const double v = 1 - u;
  return 3 * (v * v * (p1 - p0) + 2 * v * u * (p2 - p1) + u * u * (p3 - p2));
}

// Segment from key a to key b = a + 1 of one channel, at time x inside it.
Sample bezier_segment(const KeysRef& co, const KeysRef& right, const KeysRef& left, Eigen::Index a, double x) {
  const Eigen::Index b = a + 1;
  double x0 = co(a, 0), y0 = co(a, 1), x3 = co(b, 0), y3 = co(b, 1);
  double x1 = right(a, 0), y1 = right(a, 1), x2 = left(b, 0), y2 = left(b, 1);
  // BKE_fcurve_correct_bezpart: a handle reaching past the segment's time span is shortened to it.
  const double len = x3 - x0, len1 = std::abs(x0 - x1), len2 = std::abs(x3 - x2);
  if (len1 > len) {
    const double f = len / len1;
    x1 = x0 - f * (x0 - x1), y1 = y0 - f * (y0 - y1);
  }
  if (len2 > len) {
    const double f = len / len2;
    x2 = x3 - f * (x3 - x2), y2 = y3 - f * (y3 - y2);
  }
  // x(u) = x: Newton steps kept inside a bisection bracket (x(0) <= x <= x(1)).
  double lo = 0, hi = 1, u = (x - x0) / len;
  for (int it = 0; it < 60; ++it) {
    const double f = cubic(x0, x1, x2, x3, u) - x;
    if (std::abs(f) <= 1e-13 * std::max(1.0, std::abs(x))) break;
    (f < 0 ? lo : hi) = u;
    const double d = cubic_derivative(x0, x1, x2, x3, u);
    double next = d != 0 ? u - f / d : 0.5 * (lo + hi);
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
    if (hi - lo < 1e-15) break;
    u = next;
  }
  double dx = cubic_derivative(x0, x1, x2, x3, u);
  double dy = cubic_derivative(y0, y1, y2, y3, u);
  if (std::abs(dx) < 1e-12 * len) {  // zero-length handle at an end: the limit, just inside
    const double v = std::min(std::max(u, 1e-6), 1 - 1e-6);
    dx = cubic_derivative(x0, x1, x2, x3, v), dy = cubic_derivative(y0, y1, y2, y3, v);
  }
  return {cubic(y0, y1, y2, y3, u), dx != 0 ? dy / dx : 0.0};
}

// One channel (keys k0..k1-1) at time x.
Sample channel_at(const KeysRef& co, const KeysRef& left, const KeysRef& right, const Eigen::Ref<const Eigen::VectorXi>& ipo,
                  int extend, Eigen::Index k0, Eigen::Index k1, double x, Eigen::Index& hint) {
  const Eigen::Index last = k1 - 1;
  const auto extrapolate = [&](Eigen::Index end, Eigen::Index neighbour, bool before) -> Sample {
    const double y = co(end, 1);
    if (ipo(end) == 0 || extend == 0 || k1 - k0 == 1) return {y, 0.0};
    double slope = 0;
    if (ipo(end) == 1) {
      const double h = co(neighbour, 0) - co(end, 0);
      slope = h != 0 ? (co(neighbour, 1) - y) / h : 0.0;
    } else {
      const double hx = before ? co(end, 0) - left(end, 0) : co(end, 0) - right(end, 0);
      const double hy = before ? y - left(end, 1) : y - right(end, 1);
      slope = hx != 0 ? hy / hx : 0.0;
    }
    return {y + slope * (x - co(end, 0)), slope};
  };
  if (x <= co(k0, 0)) return extrapolate(k0, k0 + 1, true);
  if (x >= co(last, 0)) return extrapolate(last, last - 1, false);
  // The segment lo..hi = lo+1 that holds x: a few steps on from the previous time's segment
  // (times usually come in order), else a binary search.
  Eigen::Index lo = k0, hi = last;  // co(lo) < x < co(hi)
  Eigen::Index g = std::min(std::max(hint, k0), last - 1);
  for (int step = 0; step < 4 && g < last - 1 && co(g + 1, 0) <= x; ++step) ++g;
  if (co(g, 0) <= x && x < co(g + 1, 0)) {
    lo = g, hi = g + 1;
  } else {
    while (hi - lo > 1) {
      const Eigen::Index mid = (lo + hi) / 2;
      (co(mid, 0) <= x ? lo : hi) = mid;
    }
  }
  hint = lo;
  Eigen::Index a = lo;
  if (std::abs(co(hi, 0) - x) < kExact) a = hi;
  if (std::abs(co(a, 0) - x) < kExact) {  // on a key: its value, the slope of the segment it starts
    if (a == last) return {co(a, 1), 0.0};
    if (ipo(a) == 0) return {co(a, 1), 0.0};
    if (ipo(a) == 1) return {co(a, 1), (co(a + 1, 1) - co(a, 1)) / (co(a + 1, 0) - co(a, 0))};
    return {co(a, 1), bezier_segment(co, right, left, a, co(a, 0)).slope};
  }
  const double h = co(a + 1, 0) - co(a, 0);
  if (ipo(a) == 0 || h == 0) return {co(a, 1), 0.0};
  if (ipo(a) == 1) {
    const double s = (co(a + 1, 1) - co(a, 1)) / h;
    return {co(a, 1) + s * (x - co(a, 0)), s};
  }
  const double y0 = co(a, 1), y3 = co(a + 1, 1);
  const double eps = 1.1920929e-07;  // Blender's flat-segment shortcut (FLT_EPSILON)
  if (std::abs(y0 - y3) < eps && std::abs(right(a, 1) - left(a + 1, 1)) < eps && std::abs(left(a + 1, 1) - y3) < eps)
    return {y0, 0.0};
  return bezier_segment(co, right, left, a, x);
}

}  // namespace

void fcurve_evaluate(const Eigen::Ref<const Eigen::VectorXi>& starts, const Eigen::Ref<const Keys>& co,
                     const Eigen::Ref<const Keys>& handle_left, const Eigen::Ref<const Keys>& handle_right,
                     const Eigen::Ref<const Eigen::VectorXi>& interpolation,
                     const Eigen::Ref<const Eigen::VectorXi>& extrapolation, const Eigen::Ref<const Eigen::VectorXd>& t,
                     RowMatrix& Y, RowMatrix& D) {
  const Eigen::Index C = starts.size() - 1, K = co.rows(), S = t.size();
  require(C >= 0, "starts: expected #channels + 1 offsets");
  require(starts(0) == 0 && starts(C) == K, "starts: must run from 0 to the number of keys " + std::to_string(K));
  for (Eigen::Index c = 0; c < C; ++c)
    require(starts(c + 1) > starts(c), "starts: channel " + std::to_string(c) + " has no keys");
  require(handle_left.rows() == K && handle_right.rows() == K && interpolation.size() == K,
          "handle_left, handle_right, interpolation: expected one row per key");
  require(extrapolation.size() == C, "extrapolation: expected one value per channel");
  require(co.allFinite() && handle_left.allFinite() && handle_right.allFinite(), "keys: contain NaN or infinite values");
  require(t.allFinite(), "times: contain NaN or infinite values");
  // (messages built only on failure: these loops run once per key)
  for (Eigen::Index k = 0; k < K; ++k)
    if (interpolation(k) < 0 || interpolation(k) > 2)
      throw invalid_input("interpolation: key " + std::to_string(k) + " is not CONSTANT, LINEAR or BEZIER");
  for (Eigen::Index c = 0; c < C; ++c) {
    require(extrapolation(c) == 0 || extrapolation(c) == 1, "extrapolation: expected 0 (CONSTANT) or 1 (LINEAR)");
    for (Eigen::Index k = starts(c) + 1; k < starts(c + 1); ++k)
      if (co(k, 0) < co(k - 1, 0))
        throw invalid_input("co: key times of channel " + std::to_string(c) + " decrease");
  }
  // Channel by channel into column-major scratch (contiguous per channel), then transposed.
  Eigen::MatrixXd Yc(S, C), Dc(S, C);
  parallel_for(C, S * C >= 65536 ? 2 : C + 1, [&](std::ptrdiff_t c) {
    Eigen::Index hint = starts(c);
    for (Eigen::Index s = 0; s < S; ++s) {
      const Sample v = channel_at(co, handle_left, handle_right, interpolation, extrapolation(c), starts(c),
                                  starts(c + 1), t(s), hint);
      Yc(s, c) = v.value;
      Dc(s, c) = v.slope;
    }
  }, 1);
  Y = Yc;
  D = Dc;
}

}  // namespace marionette
