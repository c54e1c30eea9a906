#include "marionette/math/arc_length.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "curve_detail.h"
#include "marionette/math/bernstein.h"
#include "marionette/math/bezier_derivative.h"

namespace marionette {

namespace {
constexpr int kGaussPoints = 8;  // exact for polynomials of degree 15
constexpr int kMaxDepth = 48;    // bisections of one starting interval
constexpr double kEps = std::numeric_limits<double>::epsilon();

// P_n(z) and P_n'(z) by the three-term recurrence.
void legendre(int n, double z, double& p, double& dp) {
  double p0 = 1.0, p1 = 0.0;  // P_j, P_(j-1)
  for (int j = 1; j <= n; ++j) {
    const double p2 = p1;
    p1 = p0;
    p0 = ((2.0 * j - 1.0) * z * p1 - (j - 1.0) * p2) / j;
  }
  p = p0;
  dp = n * (z * p0 - p1) / (z * z - 1.0);
}

// Nodes on [-1, 1] and weights of the Gauss-Legendre rule: Newton's method on
// P_n from Chebyshev-like starting guesses, w_i = 2 / ((1 - x_i^2) P_n'(x_i)^2).
struct GaussLegendre {
  std::array<double, kGaussPoints> x{}, w{};
  GaussLegendre() {
    const double pi = std::acos(-1.0);
    for (int i = 0; i < kGaussPoints; ++i) {
      double z = std::cos(pi * (i + 0.75) / (kGaussPoints + 0.5)), p, dp;
      for (int it = 0; it < 100; ++it) {
        legendre(kGaussPoints, z, p, dp);
        const double step = p / dp;
        z -= step;
        if (std::abs(step) < 1e-17) break;
      }
      legendre(kGaussPoints, z, p, dp);
      x[i] = z;
      w[i] = 2.0 / ((1.0 - z * z) * dp * dp);
    }
  }
};

const GaussLegendre& gauss() {
  static const GaussLegendre rule;
  return rule;
}
}  // namespace

ArcLengthTable::ArcLengthTable(const Eigen::Ref<const CurveRows<double>>& segments, int degree,
                               const Eigen::Ref<const CurveVector<double>>& knots, double tolerance) {
  using namespace curve_detail;
  require_degree(degree, 1, "ArcLengthTable");
  const Index per = degree + 1;
  require(segments.rows() >= per && segments.rows() % per == 0,
          "ArcLengthTable: segments must be #S*(degree+1) = #S*" + std::to_string(per) + " rows, got " +
              std::to_string(segments.rows()));
  require_points(segments, per, "ArcLengthTable");
  const Index S = segments.rows() / per;
  require_knots(knots, S + 1, "ArcLengthTable");
  require(std::isfinite(tolerance) && tolerance > 0.0, "ArcLengthTable: tolerance must be a positive number");
  degree_ = degree;
  for (Index i = 0; i <= S; ++i) knots_.push_back(knot(knots, i));
  derivative_.resize(S * degree, segments.cols());
  CurveRows<double> one;
  for (Index s = 0; s < S; ++s) {
    bezier_derivative<double>(segments.middleRows(s * per, per), 1, one);
    derivative_.middleRows(s * degree, degree) = one;
  }
  t_.push_back(knots_[0]);
  s_.push_back(0.0);
  // Every segment spans [0, 1] in its local u: share the tolerance per unit of u.
  const double tol_per_u = tolerance / static_cast<double>(S);
  for (Index s = 0; s < S; ++s) {
    const std::vector<double> breaks = starting_breaks(static_cast<int>(s));
    for (size_t p = 0; p + 1 < breaks.size(); ++p)
      refine(static_cast<int>(s), breaks[p], breaks[p + 1], local_integral(static_cast<int>(s), breaks[p], breaks[p + 1]),
             0, tol_per_u);
  }
  // Rounding of the running sum and the inversion tolerance of u_at().
  error_ += (static_cast<double>(entry_segment_.size()) + 8.0) * kEps * length();
}

double ArcLengthTable::local_speed(int segment, double u) const {
  double basis[bezier_max_degree + 1];
  bernstein_basis(degree_ - 1, u, basis);
  const Eigen::Index first = static_cast<Eigen::Index>(segment) * degree_;
  double sq = 0.0;
  for (Eigen::Index c = 0; c < derivative_.cols(); ++c) {
    double v = 0.0;
    for (int j = 0; j < degree_; ++j) v += basis[j] * derivative_(first + j, c);
    sq += v * v;
  }
  return std::sqrt(sq);
}

// Uniform pieces (finer than the hodograph's wiggles) plus the local minima of
// the speed: there |f'| may have a kink (f' = 0: a cusp, or any turning point
// of a 1D curve) or nearly so, which the two-rule error estimate can misjudge
// when it falls inside an interval. The minima are the sign changes from - to +
// of (|f'|^2)' / 2 = f' . f'', found on a fine sampling and refined by bisection.
std::vector<double> ArcLengthTable::starting_breaks(int segment) const {
  const int pieces = std::max(2, degree_);
  std::vector<double> breaks;
  for (int p = 0; p <= pieces; ++p) breaks.push_back(double(p) / pieces);
  if (degree_ < 2) return breaks;  // a line has constant speed
  const Eigen::Index d = derivative_.cols();
  CurveRows<double> second;
  bezier_derivative<double>(derivative_.middleRows(static_cast<Eigen::Index>(segment) * degree_, degree_), 1, second);
  const Eigen::Index first = static_cast<Eigen::Index>(segment) * degree_;
  auto slope = [&](double u) {  // f'(u) . f''(u)
    double b1[bezier_max_degree + 1], b2[bezier_max_degree + 1], dot = 0.0;
    bernstein_basis(degree_ - 1, u, b1);
    bernstein_basis(degree_ - 2, u, b2);
    for (Eigen::Index c = 0; c < d; ++c) {
      double v1 = 0.0, v2 = 0.0;
      for (int j = 0; j < degree_; ++j) v1 += b1[j] * derivative_(first + j, c);
      for (int j = 0; j + 1 < degree_; ++j) v2 += b2[j] * second(j, c);
      dot += v1 * v2;
    }
    return dot;
  };
  const int samples = 16 * degree_;  // f'.f'' has degree 2n - 3: at most 2n - 3 roots
  double a = 0.0, ga = slope(a);
  for (int k = 1; k <= samples; ++k) {
    const double b = double(k) / samples, gb = slope(b);
    if (ga < 0.0 && gb >= 0.0) {
      double lo = a, hi = b;
      for (int it = 0; it < 60 && hi - lo > 4 * kEps; ++it) (slope(0.5 * (lo + hi)) < 0.0 ? lo : hi) = 0.5 * (lo + hi);
      breaks.push_back(0.5 * (lo + hi));
    }
    a = b, ga = gb;
  }
  std::sort(breaks.begin(), breaks.end());
  std::vector<double> kept{breaks.front()};  // drop near-duplicates
  for (double x : breaks)
    if (x - kept.back() > 1e-12) kept.push_back(x);
  kept.back() = 1.0;
  return kept;
}

double ArcLengthTable::local_integral(int segment, double a, double b) const {
  const auto& g = gauss();
  const double half = 0.5 * (b - a), mid = 0.5 * (a + b);
  double sum = 0.0;
  for (int i = 0; i < kGaussPoints; ++i) sum += g.w[i] * local_speed(segment, mid + half * g.x[i]);
  return sum * half;
}

void ArcLengthTable::refine(int segment, double a, double b, double whole, int depth, double tol_per_u) {
  const double mid = 0.5 * (a + b);
  const double left = local_integral(segment, a, mid), right = local_integral(segment, mid, b);
  const double halves = left + right, diff = std::abs(halves - whole);
  // Accept when the rules agree to this interval's share, or to rounding level.
  if (diff <= tol_per_u * (b - a) || diff <= 32.0 * kEps * halves || depth >= kMaxDepth) {
    error_ += diff;
    const double t0 = knots_[segment], t1 = knots_[segment + 1];
    t_.push_back(b == 1.0 ? t1 : t0 + b * (t1 - t0));
    s_.push_back(s_.back() + halves);
    entry_segment_.push_back(segment);
    return;
  }
  refine(segment, a, mid, left, depth + 1, tol_per_u);
  refine(segment, mid, b, right, depth + 1, tol_per_u);
}

int ArcLengthTable::segment_of(double t) const {
  return static_cast<int>(
      curve_detail::segment_of(knots_.data(), static_cast<Eigen::Index>(knots_.size()) - 1, t));
}

double ArcLengthTable::integral_from_entry(int k, double t) const {
  const int seg = entry_segment_[k];
  const double t0 = knots_[seg], h = knots_[seg + 1] - t0;
  const double a = (t_[k] - t0) / h, x = (t - t0) / h;
  if (x <= a) return 0.0;
  const double mid = 0.5 * (a + x);  // the two-half rule, as in the table
  return local_integral(seg, a, mid) + local_integral(seg, mid, x);
}

double ArcLengthTable::speed(double t) const {
  require(t >= knots_.front() && t <= knots_.back(), "ArcLengthTable.speed: t outside the curve's parameter range");
  const int seg = segment_of(t);
  const double t0 = knots_[seg], h = knots_[seg + 1] - t0;
  return local_speed(seg, (t - t0) / h) / h;
}

double ArcLengthTable::s_at(double t) const {
  require(t >= knots_.front() && t <= knots_.back(),
          "ArcLengthTable.s_at: u = " + std::to_string(t) + " outside [" + std::to_string(knots_.front()) + ", " +
              std::to_string(knots_.back()) + "]");
  const int K = static_cast<int>(entry_segment_.size());
  const int k = std::clamp(static_cast<int>(std::upper_bound(t_.begin(), t_.end(), t) - t_.begin()) - 1, 0, K - 1);
  return s_[k] + integral_from_entry(k, t);
}

double ArcLengthTable::u_at(double s) const {
  require(s >= 0.0 && s <= length(),
          "ArcLengthTable.u_at: s = " + std::to_string(s) + " outside [0, length = " + std::to_string(length()) + "]");
  const int K = static_cast<int>(entry_segment_.size());
  // First table interval whose end reaches s.
  const int k = std::min(static_cast<int>(std::lower_bound(s_.begin() + 1, s_.end(), s) - (s_.begin() + 1)), K - 1);
  double lo = t_[k], hi = t_[k + 1];
  const double target = s - s_[k], span = s_[k + 1] - s_[k];
  if (target <= 0.0 || span <= 0.0) return lo;
  const double ftol = 4.0 * kEps * length();
  double x = lo + (hi - lo) * std::min(target / span, 1.0);
  for (int it = 0; it < 100; ++it) {
    const double f = integral_from_entry(k, x) - target;  // increasing in x
    if (std::abs(f) <= ftol) break;
    (f < 0.0 ? lo : hi) = x;
    if (hi - lo <= 2.0 * kEps * std::max(std::abs(lo), std::abs(hi))) break;
    const double v = speed(x);
    double next = v > 0.0 ? x - f / v : lo;
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);  // Newton left the bracket: bisect
    x = next;
  }
  return x;
}

void ArcLengthTable::u_at(const Eigen::Ref<const CurveVector<double>>& s, Eigen::Ref<CurveVector<double>> u) const {
  curve_detail::require_output(u, s.size(), 1, "ArcLengthTable.u_at");
  for (Eigen::Index i = 0; i < s.size(); ++i) u[i] = u_at(s[i]);
}

}  // namespace marionette
