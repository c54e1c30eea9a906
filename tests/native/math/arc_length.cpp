#include "marionette/math/arc_length.h"

#include <gtest/gtest.h>

#include <cmath>

#include "curve_testing.h"
#include "marionette/error.h"
#include "marionette/math/bezier.h"
#include "marionette/math/bezier_derivative.h"
#include "marionette/math/catmull_rom.h"
#include "marionette/math/cubic_basis.h"
#include "marionette/math/de_casteljau.h"

using namespace marionette;
using curve_testing::random_points;
using curve_testing::uniform;

namespace {
ArcLengthTable table(const CurveRows<double>& p, double tol) {
  return ArcLengthTable(p, static_cast<int>(p.rows()) - 1, CurveVector<double>(), tol);
}

CurveRows<double> rows(std::initializer_list<std::initializer_list<double>> r) {
  CurveRows<double> m(r.size(), r.begin()->size());
  int i = 0;
  for (auto& row : r) {
    int j = 0;
    for (double x : row) m(i, j++) = x;
    ++i;
  }
  return m;
}

// A curve with a closed-form s(u): control points and the function.
struct ClosedForm {
  const char* name;
  CurveRows<double> points;
  double (*s)(double);
};

// The Pythagorean-hodograph cubic (u - u^3/3, u^2): speed 1 + u^2.
double ph_cubic(double u) { return u + u * u * u / 3; }
// The parabola (u, u^2).
double parabola(double u) { return u * std::sqrt(1 + 4 * u * u) / 2 + std::asinh(2 * u) / 4; }
// The semicubical parabola (w^2, w^3), w = u - 1/2: a cusp (zero speed) at u = 1/2.
double cusp_primitive(double w) { return (w < 0 ? -1 : 1) * (std::pow(4 + 9 * w * w, 1.5) - 8) / 27; }
double cusp(double u) { return cusp_primitive(u - 0.5) - cusp_primitive(-0.5); }

std::vector<ClosedForm> closed_forms() {
  CurveRows<double> mono = rows({{0.25, -0.125}, {-1, 0.75}, {1, -1.5}, {0, 1}}), cusp_points;  // (w^2, w^3) in powers of u
  convert_cubic_basis<double>(mono, CubicBasis::monomial, CubicBasis::bezier, cusp_points);
  return {{"ph_cubic", rows({{0, 0}, {1.0 / 3, 0}, {2.0 / 3, 1.0 / 3}, {2.0 / 3, 1}}), ph_cubic},
          {"parabola", rows({{0, 0}, {0.5, 0}, {1, 1}}), parabola},
          {"cusp", cusp_points, cusp}};
}

// Composite Simpson of |f'| on [0, u] in long double: the independent reference for random curves.
double simpson_length(const CurveRows<double>& p, double u, int panels = 20000) {
  CurveRows<double> d;
  bezier_derivative<double>(p, 1, d);
  const CurveVector<double> x = CurveVector<double>::LinSpaced(2 * panels + 1, 0, u);
  const CurveRows<double> v = curve_testing::bezier_at(d, x);
  long double sum = 0;
  for (Eigen::Index i = 0; i < x.size(); ++i)
    sum += (i == 0 || i == x.size() - 1 ? 1 : (i % 2 ? 4 : 2)) * static_cast<long double>(v.row(i).norm());
  return static_cast<double>(sum * u / (6.0L * panels));
}

// A 1D curve's length on [0, u] is its total variation: sum |f(x_(i+1)) - f(x_i)|
// on a fine sampling (short by O(h^2 |f''|) per turning point).
double total_variation(const CurveRows<double>& p, double u, int samples = 200001) {
  const CurveVector<double> x = CurveVector<double>::LinSpaced(samples, 0, u);
  const CurveRows<double> v = curve_testing::bezier_at(p, x);
  long double sum = 0;
  for (int i = 1; i < samples; ++i) sum += std::abs(static_cast<long double>(v(i, 0)) - v(i - 1, 0));
  return static_cast<double>(sum);
}

// Independent length on [0, u]: Simpson for d >= 2 (|f'| smooth unless a cusp),
// total variation for d = 1 (|f'| has a kink at every turning point).
double reference_length(const CurveRows<double>& p, double u) {
  return p.cols() == 1 ? total_variation(p, u) : simpson_length(p, u);
}
}  // namespace

TEST(curves_arc_length, straight_line_has_the_length_of_its_chord) {
  for (int trial = 0; trial < 100; ++trial) {
    const int n = curve_testing::uniform_int(1, 20);
    const CurveRows<double> ends = random_points(2, 3, 10);
    CurveVector<double> w = curve_testing::samples(n + 1, 0, 1);
    std::sort(w.data(), w.data() + w.size());  // monotone along the line: uneven speed, no turning back
    CurveRows<double> p(n + 1, 3);
    for (int i = 0; i <= n; ++i) p.row(i) = ends.row(0) + w[i] * (ends.row(1) - ends.row(0));
    const ArcLengthTable t = table(p, 1e-10);
    const double L = (ends.row(1) - ends.row(0)).norm();
    EXPECT_NEAR(t.length(), L, std::max(t.error_bound(), 1e-14 * L));
    EXPECT_LE(t.error_bound(), 1e-10 + 1e-12 * L);
  }
}

TEST(curves_arc_length, closed_forms_within_the_reported_bound) {
  for (const ClosedForm& c : closed_forms())
    for (double tol : {1e-3, 1e-6, 1e-9, 1e-12}) {
      const ArcLengthTable t = table(c.points, tol);
      const double bound = t.error_bound();
      EXPECT_LE(bound, tol + 1e-12) << c.name;
      EXPECT_NEAR(t.length(), c.s(1.0), bound) << c.name << " tol " << tol;
      for (int k = 0; k < 200; ++k) {
        const double u = k == 0 ? 0.5 : uniform(0, 1), s = uniform(0, t.length());
        EXPECT_NEAR(t.s_at(u), c.s(u), bound) << c.name << " u " << u;
        const double back = t.u_at(s);  // g(g^-1(s)) = s, with g the closed form
        EXPECT_NEAR(c.s(back), s, bound) << c.name << " s " << s;
        EXPECT_NEAR(t.s_at(back), s, 1e-14 * (1 + s)) << c.name;
      }
    }
}

TEST(curves_arc_length, quarter_circle_bezier_is_nearly_a_quarter_circle) {
  const double k = 4.0 / 3.0 * (std::sqrt(2.0) - 1.0);  // the usual handle length
  const ArcLengthTable t = table(rows({{1, 0}, {1, k}, {k, 1}, {0, 1}}), 1e-12);
  EXPECT_NEAR(t.length(), std::acos(-1.0) / 2, 2.73e-4 * std::acos(-1.0) / 2);  // radius error <= 2.73e-4
  EXPECT_GT(std::abs(t.length() - std::acos(-1.0) / 2), 1e-6);  // but it is not a circle
}

TEST(curves_arc_length, random_curves_match_simpson_and_subdivision) {
  for (int trial = 0; trial < 40; ++trial) {
    const int n = curve_testing::uniform_int(1, 12);
    const CurveRows<double> p = random_points(n + 1, curve_testing::uniform_int(1, 4));
    const ArcLengthTable t = table(p, 1e-10);
    const double u = uniform(0, 1);
    EXPECT_NEAR(t.length(), reference_length(p, 1.0), 1e-7 * t.length()) << n << " " << p.cols();
    EXPECT_NEAR(t.s_at(u), reference_length(p, u), 1e-7 * t.length()) << n << " " << p.cols();
    CurveRows<double> left, right;  // the halves of a split add up
    de_casteljau_split<double>(p, u, left, right);
    EXPECT_NEAR(table(left, 1e-11).length() + table(right, 1e-11).length(), t.length(), 1e-9);
    // The table is increasing and u_at inverts s_at.
    for (size_t k = 1; k < t.s_table().size(); ++k) {
      EXPECT_GT(t.u_table()[k], t.u_table()[k - 1]);
      EXPECT_GE(t.s_table()[k], t.s_table()[k - 1]);
    }
    const CurveVector<double> s = CurveVector<double>::LinSpaced(50, 0, t.length());
    CurveVector<double> back(50);
    t.u_at(s, back);
    for (int k = 0; k < 50; ++k) EXPECT_NEAR(t.s_at(back[k]), s[k], 1e-13 * (1 + t.length()));
  }
}

TEST(curves_arc_length, large_batches_invert_s_at_like_single_queries) {
  // A batch large enough to run on several threads: every u is the scalar u_at's
  // and inverts s_at, on a spline with corners and a cusp-like slow stretch; a bad
  // s anywhere in the batch throws before any work.
  CurveRows<double> p = random_points(40, 3);
  p.row(9) = p.row(10);  // a vanishing end speed inside the spline (rows 8..11 are one cubic)
  const ArcLengthTable t(p, 3, CurveVector<double>(), 1e-10);
  const Eigen::Index m = 20000;
  CurveVector<double> s = CurveVector<double>::LinSpaced(m, 0, t.length()), u(m);
  t.u_at(s, u);
  for (Eigen::Index k = 0; k < m; k += 7) {
    EXPECT_EQ(u[k], t.u_at(s[k])) << k;
    EXPECT_NEAR(t.s_at(u[k]), s[k], 1e-13 * (1 + t.length())) << k;
  }
  for (Eigen::Index k = 1; k < m; ++k) ASSERT_GE(u[k], u[k - 1]) << k;
  s[m / 2] = -1e-9;
  EXPECT_THROW(t.u_at(s, u), invalid_input);
}

TEST(curves_arc_length, splines_add_their_segments) {
  const CurveRows<double> p = random_points(6, 3);
  CurveVector<double> knots = curve_testing::random_knots(6);
  CurveRows<double> seg;
  catmull_rom<double>(p, knots, CatmullRomEnds::linear, seg);
  const ArcLengthTable t(seg, 3, knots, 1e-10);
  double total = 0;
  for (int i = 0; i < 5; ++i) {
    EXPECT_NEAR(t.s_at(knots[i]), total, 1e-9);
    const ArcLengthTable one = table(seg.middleRows(4 * i, 4), 1e-11);
    total += one.length();
    // speed in t is the segment's speed in u over the knot spacing
    EXPECT_NEAR(t.speed(0.5 * (knots[i] + knots[i + 1])) * (knots[i + 1] - knots[i]), one.speed(0.5), 1e-12);
  }
  EXPECT_NEAR(t.length(), total, 1e-9);
  EXPECT_EQ(t.u_at(0.0), knots[0]);
  EXPECT_NEAR(t.u_at(t.length()), knots[5], 1e-12);
}

TEST(curves_arc_length, a_curve_that_stands_still) {
  const CurveRows<double> p = CurveRows<double>::Constant(4, 3, 1.5);
  const ArcLengthTable t = table(p, 1e-9);
  EXPECT_EQ(t.length(), 0.0);
  EXPECT_EQ(t.u_at(0.0), 0.0);
  EXPECT_EQ(t.s_at(0.7), 0.0);
}

TEST(curves_arc_length, rejects_bad_input) {
  const CurveRows<double> p = random_points(4, 3);
  const CurveVector<double> none;
  EXPECT_THROW(ArcLengthTable(p, 3, none, 0.0), invalid_input);
  EXPECT_THROW(ArcLengthTable(p, 3, none, -1.0), invalid_input);
  EXPECT_THROW(ArcLengthTable(p, 3, none, NAN), invalid_input);
  EXPECT_THROW(ArcLengthTable(p.topRows(1), 0, none, 1e-9), invalid_input);
  EXPECT_THROW(ArcLengthTable(p, 2, none, 1e-9), invalid_input);  // 4 rows are not a multiple of 3
  CurveVector<double> knots(2);
  knots << 1, 1;
  EXPECT_THROW(ArcLengthTable(p, 3, knots, 1e-9), invalid_input);
  CurveRows<double> bad = p;
  bad(1, 1) = NAN;
  EXPECT_THROW(ArcLengthTable(bad, 3, none, 1e-9), invalid_input);
  const ArcLengthTable t = table(p, 1e-9);
  EXPECT_THROW(t.u_at(-1e-9), invalid_input);
  EXPECT_THROW(t.u_at(t.length() * (1 + 1e-12) + 1e-300), invalid_input);
  EXPECT_THROW(t.u_at(NAN), invalid_input);
  EXPECT_THROW(t.s_at(1.1), invalid_input);
  EXPECT_THROW(t.s_at(NAN), invalid_input);
}
