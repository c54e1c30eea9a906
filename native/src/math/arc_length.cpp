#include "marionette/math/arc_length.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "curve_detail.h"
#include "marionette/math/bernstein.h"
#include "marionette/error.h"
#include "marionette/math/bezier_derivative.h"
#include "marionette/parallel.h"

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

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define MARIONETTE_ISA_CLONES __attribute__((target_clones("default", "arch=x86-64-v3", "arch=x86-64-v4")))
#else
#define MARIONETTE_ISA_CLONES
#endif

constexpr int kNodes = 2 * kGaussPoints;  // the two-half rule's nodes (and the Chebyshev points)

// out[i] = |sum_j B_j^n(u[i]) P_j| for count <= kNodes parameters at once: P is
// one segment's hodograph, (n+1) by d row-major. The loops run across the nodes
// so that they vectorise (the basis as in bernstein_basis, node by node).
MARIONETTE_ISA_CLONES void hodograph_speeds(const double* P, int n, Eigen::Index d, const double* u, int count,
                                            double* out) {
  double basis[bezier_max_degree + 1][kNodes], t[kNodes], q[kNodes], sq[kNodes];
  for (int i = 0; i < kNodes; ++i) {
    const double s = i < count ? u[i] : 0.0;
    basis[0][i] = 1.0, t[i] = 1.0 - s, q[i] = 1.0, sq[i] = 0.0;
  }
  for (int j = 1; j <= n; ++j)
    for (int i = 0; i < kNodes; ++i) basis[j][i] = basis[j - 1][i] * (i < count ? u[i] : 0.0);
  for (int j = n; j >= 0; --j) {
    const double c = binomial(n, j);
    for (int i = 0; i < kNodes; ++i) {
      basis[j][i] *= c * q[i];
      q[i] *= t[i];
    }
  }
  for (Eigen::Index c = 0; c < d; ++c) {
    double v[kNodes] = {};
    for (int j = 0; j <= n; ++j) {
      const double p = P[j * d + c];
      for (int i = 0; i < kNodes; ++i) v[i] += basis[j][i] * p;
    }
    for (int i = 0; i < kNodes; ++i) sq[i] += v[i] * v[i];
  }
  for (int i = 0; i < count; ++i) out[i] = std::sqrt(sq[i]);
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
  build_inverse_guess();
}

// Per table interval, the Chebyshev interpolant p of the speed on kCheb points
// and its integral G (degree kCheb, G(-1) = 0), in sigma in [-1, 1] across the
// interval: G is within rounding of g - s_k wherever the table's rule converged,
// so Newton on it (cheap: Clenshaw sums) leaves u_at one or two evaluations of
// the quadrature itself, which decides.
void ArcLengthTable::build_inverse_guess() {
  const int K = static_cast<int>(entry_segment_.size());
  static const std::array<std::array<double, kCheb>, kCheb> cosines = [] {
    std::array<std::array<double, kCheb>, kCheb> c{};
    const double pi = std::acos(-1.0);
    for (int j = 0; j < kCheb; ++j)
      for (int m = 0; m < kCheb; ++m) c[j][m] = std::cos(j * pi * (m + 0.5) / kCheb);
    return c;
  }();
  cheb_.assign(static_cast<size_t>(K) * kChebStride, 0.0);
  for (int k = 0; k < K; ++k) {
    const int seg = entry_segment_[k];
    const double t0 = knots_[seg], h = knots_[seg + 1] - t0;
    const double a = (t_[k] - t0) / h, b = (t_[k + 1] - t0) / h, half = 0.5 * (b - a), mid = 0.5 * (a + b);
    double u[kCheb], f[kCheb];
    for (int m = 0; m < kCheb; ++m) u[m] = mid + half * cosines[1][m];
    hodograph_speeds(derivative_.row(static_cast<Eigen::Index>(seg) * degree_).data(), degree_ - 1,
                     derivative_.cols(), u, kCheb, f);
    double* p = &cheb_[static_cast<size_t>(k) * kChebStride];  // kCheb speed coefficients, then a 0
    double* G = p + kCheb + 1;                                     // kCheb + 1 integral coefficients
    for (int j = 0; j < kCheb; ++j) {
      double sum = 0.0;
      for (int m = 0; m < kCheb; ++m) sum += f[m] * cosines[j][m];
      p[j] = (j == 0 ? 1.0 : 2.0) * sum / kCheb;
    }
    // Integral of sum p_j T_j, times half (d u / d sigma): T_0 -> T_1, T_j -> T_(j+1)/(2(j+1)) - T_(j-1)/(2(j-1)).
    auto coef = [&](int j) { return j < kCheb ? p[j] : 0.0; };
    G[1] = half * (coef(0) - 0.5 * coef(2));
    for (int j = 2; j <= kCheb; ++j) G[j] = half * (coef(j - 1) - coef(j + 1)) / (2.0 * j);
    double at_minus_one = 0.0;
    for (int j = 1; j <= kCheb; ++j) at_minus_one += (j % 2 ? -G[j] : G[j]);
    G[0] = -at_minus_one;
    // d sigma / d tau at both ends (tau = target / span), for a cubic Hermite start;
    // linear (2) where the speed vanishes at an end.
    double p_lo = 0.0, p_hi = 0.0;
    for (int j = 0; j < kCheb; ++j) p_hi += p[j], p_lo += (j % 2 ? -p[j] : p[j]);
    const double span = s_[k + 1] - s_[k], slope = 2.0;
    double* ends = G + kCheb + 1;
    ends[0] = half * p_lo > 0.25 * span ? span / (half * p_lo) : slope;
    ends[1] = half * p_hi > 0.25 * span ? span / (half * p_hi) : slope;
  }
}


void ArcLengthTable::inverse_guesses(const int* ks, const double* targets, int count, double* out) const {
  // Up to kLanes queries side by side: each one's Clenshaw sums are a chain of
  // dependent operations, and interleaving independent chains keeps the core busy.
  // Every lane does exactly the arithmetic of a single query (count = 1).
  const double *P[kLanes], *G[kLanes];
  double x[kLanes], lo[kLanes], hi[kLanes], half[kLanes], mid[kLanes], t0[kLanes], h[kLanes], ftol[kLanes];
  bool active[kLanes];
  for (int l = 0; l < count; ++l) {
    const int k = ks[l];
    P[l] = &cheb_[static_cast<size_t>(k) * kChebStride];
    G[l] = P[l] + kCheb + 1;
    const double span = s_[k + 1] - s_[k];
    const int seg = entry_segment_[k];
    t0[l] = knots_[seg], h[l] = knots_[seg + 1] - t0[l];
    const double a = (t_[k] - t0[l]) / h[l], b = (t_[k + 1] - t0[l]) / h[l];
    half[l] = 0.5 * (b - a), mid[l] = 0.5 * (a + b);
    // Cubic Hermite in tau through (0, -1) and (1, 1) with the end slopes.
    const double tau = targets[l] / span, m0 = G[l][kCheb + 1], m1 = G[l][kCheb + 2];
    const double t2 = tau * tau, t3 = t2 * tau;
    x[l] = std::clamp(-(2 * t3 - 3 * t2 + 1) + m0 * (t3 - 2 * t2 + tau) + (3 * t2 - 2 * t3) + m1 * (t3 - t2),
                      -1.0, 1.0);
    lo[l] = -1.0, hi[l] = 1.0, ftol[l] = 2.0 * kEps * span, active[l] = true;
  }
  // Two Newton steps from the Hermite start reach G's accuracy where the start is
  // good (error e -> e^2 -> e^4); where it is not (a vanishing end speed), u_at's
  // own iteration finishes from a point inside the interval.
  for (int it = 0; it < 2; ++it) {
    double c1[kLanes], c2[kLanes], e1[kLanes], e2[kLanes], x2[kLanes];
    for (int l = 0; l < count; ++l) c1[l] = c2[l] = e1[l] = e2[l] = 0.0, x2[l] = 2.0 * x[l];
    for (int j = kCheb; j >= 1; --j)  // Clenshaw on G and p (padded with a 0) together
      for (int l = 0; l < count; ++l) {
        const double c0 = G[l][j] + x2[l] * c1[l] - c2[l], e0 = P[l][j] + x2[l] * e1[l] - e2[l];
        c2[l] = c1[l], c1[l] = c0, e2[l] = e1[l], e1[l] = e0;
      }
    for (int l = 0; l < count; ++l) {
      if (!active[l]) continue;
      const double f = G[l][0] + x[l] * c1[l] - c2[l] - targets[l];
      if (std::abs(f) <= ftol[l]) {
        active[l] = false;
        continue;
      }
      (f < 0.0 ? lo[l] : hi[l]) = x[l];
      const double v = half[l] * (P[l][0] + x[l] * e1[l] - e2[l]);
      double next = v > 0.0 ? x[l] - f / v : 0.5 * (lo[l] + hi[l]);
      if (!(next > lo[l] && next < hi[l])) next = 0.5 * (lo[l] + hi[l]);  // left the bracket: bisect
      x[l] = next;
    }
  }
  for (int l = 0; l < count; ++l) out[l] = t0[l] + (mid[l] + half[l] * x[l]) * h[l];
}

double ArcLengthTable::local_speed(int segment, double u) const {
  double v;
  hodograph_speeds(derivative_.row(static_cast<Eigen::Index>(segment) * degree_).data(), degree_ - 1,
                   derivative_.cols(), &u, 1, &v);
  return v;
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
  double u[kGaussPoints], v[kGaussPoints];
  for (int i = 0; i < kGaussPoints; ++i) u[i] = mid + half * g.x[i];
  hodograph_speeds(derivative_.row(static_cast<Eigen::Index>(segment) * degree_).data(), degree_ - 1,
                   derivative_.cols(), u, kGaussPoints, v);
  double sum = 0.0;
  for (int i = 0; i < kGaussPoints; ++i) sum += g.w[i] * v[i];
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
  return two_halves(seg, a, mid, x);
}

// local_integral(a, mid) + local_integral(mid, b), the 16 speeds in one call.
double ArcLengthTable::two_halves(int segment, double a, double mid, double b) const {
  const auto& g = gauss();
  const double h1 = 0.5 * (mid - a), m1 = 0.5 * (a + mid), h2 = 0.5 * (b - mid), m2 = 0.5 * (mid + b);
  double u[kNodes], v[kNodes];
  for (int i = 0; i < kGaussPoints; ++i) u[i] = m1 + h1 * g.x[i], u[kGaussPoints + i] = m2 + h2 * g.x[i];
  hodograph_speeds(derivative_.row(static_cast<Eigen::Index>(segment) * degree_).data(), degree_ - 1,
                   derivative_.cols(), u, kNodes, v);
  double left = 0.0, right = 0.0;
  for (int i = 0; i < kGaussPoints; ++i) left += g.w[i] * v[i], right += g.w[i] * v[kGaussPoints + i];
  return left * h1 + right * h2;
}

double ArcLengthTable::speed(double t) const {
  require(t >= knots_.front() && t <= knots_.back(), "ArcLengthTable.speed: t outside the curve's parameter range");
  const int seg = segment_of(t);
  const double t0 = knots_[seg], h = knots_[seg + 1] - t0;
  return local_speed(seg, (t - t0) / h) / h;
}

double ArcLengthTable::s_at(double t) const {
  if (!(t >= knots_.front() && t <= knots_.back()))  // the message only on failure: this runs per query
    throw invalid_input("ArcLengthTable.s_at: u = " + std::to_string(t) + " outside [" +
                        std::to_string(knots_.front()) + ", " + std::to_string(knots_.back()) + "]");
  const int K = static_cast<int>(entry_segment_.size());
  const int k = std::clamp(static_cast<int>(std::upper_bound(t_.begin(), t_.end(), t) - t_.begin()) - 1, 0, K - 1);
  return s_[k] + integral_from_entry(k, t);
}

int ArcLengthTable::locate(double s, double& target) const {
  if (!(s >= 0.0 && s <= length()))  // the message only on failure: this runs per query
    throw invalid_input("ArcLengthTable.u_at: s = " + std::to_string(s) + " outside [0, length = " +
                        std::to_string(length()) + "]");
  const int K = static_cast<int>(entry_segment_.size());
  // First table interval whose end reaches s.
  const int k = std::min(static_cast<int>(std::lower_bound(s_.begin() + 1, s_.end(), s) - (s_.begin() + 1)), K - 1);
  target = s - s_[k];
  return target <= 0.0 || s_[k + 1] - s_[k] <= 0.0 ? -1 - k : k;  // negative: u is t_k
}

double ArcLengthTable::finish_u(int k, double target, double x) const {
  double lo = t_[k], hi = t_[k + 1];
  x = std::clamp(x, lo, hi);
  const double ftol = 4.0 * kEps * length();
  for (int it = 0; it < 100; ++it) {
    const double f = integral_from_entry(k, x) - target;  // increasing in x
    if (std::abs(f) <= ftol) break;
    (f < 0.0 ? lo : hi) = x;
    if (hi - lo <= 2.0 * kEps * std::max(std::abs(lo), std::abs(hi))) break;
    const int seg = entry_segment_[k];
    const double t0 = knots_[seg], h = knots_[seg + 1] - t0;
    const double v = local_speed(seg, (x - t0) / h) / h;
    double next = v > 0.0 ? x - f / v : lo;
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);  // Newton left the bracket: bisect
    x = next;
  }
  return x;
}

double ArcLengthTable::u_at(double s) const {
  double target;
  const int k = locate(s, target);
  if (k < 0) return t_[-1 - k];
  double x;
  inverse_guesses(&k, &target, 1, &x);
  return finish_u(k, target, x);
}

void ArcLengthTable::u_at(const Eigen::Ref<const CurveVector<double>>& s, Eigen::Ref<CurveVector<double>> u) const {
  curve_detail::require_output(u, s.size(), 1, "ArcLengthTable.u_at");
  // Checked first, so that the (parallel) loop cannot throw; the first bad s is named.
  for (Eigen::Index i = 0; i < s.size(); ++i)
    if (!(s[i] >= 0.0 && s[i] <= length())) u_at(s[i]);
  // About 0.2 us a query: a second core pays from a few thousand on (measured
  // with bench_curves' row).
  parallel_chunks(s.size(), 4096, [&](std::ptrdiff_t a, std::ptrdiff_t b) {
    // As u_at(s[i]) one by one, with the starting guesses kLanes at a time.
    int ks[kLanes], count = 0;
    double targets[kLanes], guesses[kLanes];
    std::ptrdiff_t where[kLanes];
    auto flush = [&] {
      inverse_guesses(ks, targets, count, guesses);
      for (int l = 0; l < count; ++l) u[where[l]] = finish_u(ks[l], targets[l], guesses[l]);
      count = 0;
    };
    for (std::ptrdiff_t i = a; i < b; ++i) {
      double target;
      const int k = locate(s[i], target);
      if (k < 0) {
        u[i] = t_[-1 - k];
        continue;
      }
      ks[count] = k, targets[count] = target, where[count] = i;
      if (++count == kLanes) flush();
    }
    if (count) flush();
  }, 1024);
}

}  // namespace marionette

#undef MARIONETTE_ISA_CLONES
