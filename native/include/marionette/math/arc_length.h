#pragma once
// Arc length parameterization s = g(t) of a piecewise Bezier curve, and its
// inverse t = g^-1(s), for moving along a path at a controlled speed.
//
// g(t) = integral from t_0 to t of |f'(t)| dt is tabulated by adaptive
// Gauss-Legendre quadrature: an interval is accepted when the 8-point rule on it
// and on its two halves agree to within its share of the tolerance; the table
// keeps the two-half value. Each segment starts from uniform pieces split
// further at the minima of the speed, where |f'| can have a kink (cusps, and
// every turning point of a 1D curve). Between table entries g is evaluated by the same
// quadrature, and inverted by Newton's method safeguarded by bisection, started
// from a per-interval Chebyshev interpolant of g (so that one evaluation of the
// quadrature usually decides).
// Computed in double whatever the input precision.
#include <Eigen/Core>
#include <vector>

#include "marionette/math/curve_types.h"

namespace marionette {

class ArcLengthTable {
 public:
  // segments:  #S*(n+1) by d control points, segment s in rows s(n+1)..s(n+1)+n
  //            (one Bezier curve of degree n: S = 1, u in [0, 1])
  // degree:    n, 1..bezier_max_degree
  // knots:     #S+1 strictly increasing parameters, or empty for 0, 1, ..., S
  // tolerance: > 0, absolute target for |s_at(t) - g(t)| over the whole curve
  //            (rounding puts a floor of a few eps * length under it)
  ArcLengthTable(const Eigen::Ref<const CurveRows<double>>& segments, int degree,
                 const Eigen::Ref<const CurveVector<double>>& knots, double tolerance);

  double length() const { return s_.back(); }
  // Estimated bound on |s_at(t) - g(t)| for every t, and on |g(u_at(s)) - s|:
  // the sum of the accepted intervals' two-rule differences (each overestimates
  // the error of the kept value), plus the rounding and inversion allowances.
  double error_bound() const { return error_; }
  // g(t) for t in [t_0, t_S]; throws invalid_input outside.
  double s_at(double t) const;
  // g^-1(s) for s in [0, length()]; throws invalid_input outside. Where the curve
  // stands still (|f'| = 0 on an interval) the smallest such t is returned.
  double u_at(double s) const;
  // Reparametrization: u(k) = u_at(s(k)); u has #s entries.
  void u_at(const Eigen::Ref<const CurveVector<double>>& s, Eigen::Ref<CurveVector<double>> u) const;
  // |df/dt| at t in [t_0, t_S].
  double speed(double t) const;
  // The table: breakpoints t_k (#K+1, from t_0 to t_S) and s_k = g(t_k).
  const std::vector<double>& u_table() const { return t_; }
  const std::vector<double>& s_table() const { return s_; }

 private:
  double local_speed(int segment, double u) const;           // |df_s/du|
  double local_integral(int segment, double a, double b) const;  // 8-point rule on [a, b] in local u
  std::vector<double> starting_breaks(int segment) const;
  void refine(int segment, double a, double b, double whole, int depth, double tol_per_u);
  int segment_of(double t) const;
  double integral_from_entry(int k, double t) const;  // g(t) - s_k, t in [t_k, t_(k+1)]
  double two_halves(int segment, double a, double mid, double b) const;
  void build_inverse_guess();
  static constexpr int kLanes = 4;  // queries whose starting guesses are computed side by side
  // u_at's starts for count <= kLanes queries s = s_k + target in table intervals k.
  void inverse_guesses(const int* k, const double* target, int count, double* out) const;
  int locate(double s, double& target) const;  // table interval of s (-1 - k: u is t_k); throws outside
  double finish_u(int k, double target, double x) const;  // u_at's own iteration from x

  int degree_ = 0;
  std::vector<double> knots_;          // #S+1
  CurveRows<double> derivative_;       // #S*n by d, each segment's hodograph (local u)
  std::vector<double> t_, s_;          // table
  std::vector<int> entry_segment_;     // segment of table interval k
  static constexpr int kCheb = 16;     // Chebyshev points per table interval
  static constexpr int kChebStride = 2 * kCheb + 4;
  std::vector<double> cheb_;           // #K by kChebStride: speed and integral coefficients, end slopes
  double error_ = 0.0;
};

}  // namespace marionette
