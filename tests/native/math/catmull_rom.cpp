#include "marionette/math/catmull_rom.h"

#include <gtest/gtest.h>

#include "curve_testing.h"
#include "marionette/error.h"
#include "marionette/math/bezier_spline.h"

using namespace marionette;
using curve_testing::random_knots;
using curve_testing::random_points;
using curve_testing::segment_end;
using curve_testing::spacing;

namespace {
CurveRows<double> segments(const CurveRows<double>& p, const CurveVector<double>& knots, CatmullRomEnds ends) {
  CurveRows<double> seg;
  catmull_rom<double>(p, knots, ends, seg);
  return seg;
}
}  // namespace

TEST(curves_catmull_rom, passes_through_points_with_secant_tangents) {
  for (int trial = 0; trial < 300; ++trial) {
    const int P = curve_testing::uniform_int(3, 10), d = curve_testing::uniform_int(1, 4);
    const CurveRows<double> p = random_points(P, d);
    const CurveVector<double> knots = trial % 4 == 0 ? CurveVector<double>() : random_knots(P);
    auto t = [&](int i) { return knots.size() ? knots[i] : double(i); };
    const CurveRows<double> seg = segments(p, knots, CatmullRomEnds::linear);
    ASSERT_EQ(seg.rows(), 4 * (P - 1));
    // Through the points: evaluate the spline at the knots.
    CurveVector<double> at(P);
    for (int i = 0; i < P; ++i) at[i] = t(i);
    CurveRows<double> v(P, d);
    bezier_spline<double>(seg, 3, knots, at, 0, v);
    EXPECT_LT((v - p).cwiseAbs().maxCoeff(), 1e-14);
    for (int i = 1; i + 1 < P; ++i) {
      const Eigen::RowVectorXd want = (p.row(i + 1) - p.row(i - 1)) / (t(i + 1) - t(i - 1));
      // C1: both one-sided derivatives (df/dt, knot spacing included) equal the secant.
      EXPECT_LT((segment_end(seg, i, spacing(knots, i), 1, false) - want).cwiseAbs().maxCoeff(), 1e-12);
      EXPECT_LT((segment_end(seg, i - 1, spacing(knots, i - 1), 1, true) - want).cwiseAbs().maxCoeff(), 1e-12);
    }
  }
}

TEST(curves_catmull_rom, end_conditions) {
  for (int trial = 0; trial < 200; ++trial) {
    const int P = curve_testing::uniform_int(3, 8);
    const CurveRows<double> p = random_points(P, 3);
    const CurveVector<double> knots = random_knots(P);
    const int m = P - 1;
    const double h0 = spacing(knots, 0), h1 = spacing(knots, m - 1);
    const CurveRows<double> lin = segments(p, knots, CatmullRomEnds::linear);
    EXPECT_LT((segment_end(lin, 0, h0, 1, false) - (p.row(1) - p.row(0)) / h0).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT((segment_end(lin, m - 1, h1, 1, true) - (p.row(m) - p.row(m - 1)) / h1).cwiseAbs().maxCoeff(), 1e-12);
    // Phantom points 2p0 - p1 (at the mirrored knot) give the chord again.
    EXPECT_LT((segments(p, knots, CatmullRomEnds::phantom) - lin).cwiseAbs().maxCoeff(), 1e-12);
    // Natural: zero second derivative at both ends, C1 inside unchanged.
    const CurveRows<double> nat = segments(p, knots, CatmullRomEnds::natural);
    EXPECT_LT(segment_end(nat, 0, h0, 2, false).cwiseAbs().maxCoeff(), 1e-10);
    EXPECT_LT(segment_end(nat, m - 1, h1, 2, true).cwiseAbs().maxCoeff(), 1e-10);
    if (m > 2)  // (three points have no inner segment; maxCoeff of an empty block is undefined)
      EXPECT_LT((nat.middleRows(4, 4 * (m - 2)) - lin.middleRows(4, 4 * (m - 2))).cwiseAbs().maxCoeff(), 1e-15);
  }
}

TEST(curves_catmull_rom, two_points_give_the_straight_segment) {
  const CurveRows<double> p = random_points(2, 3);
  for (CatmullRomEnds ends : {CatmullRomEnds::linear, CatmullRomEnds::phantom, CatmullRomEnds::natural}) {
    const CurveRows<double> seg = segments(p, CurveVector<double>(), ends);
    for (int j = 0; j < 4; ++j)
      EXPECT_LT((seg.row(j) - (p.row(0) + (j / 3.0) * (p.row(1) - p.row(0)))).cwiseAbs().maxCoeff(), 1e-15);
  }
}

TEST(curves_catmull_rom, float_is_close_to_double) {
  const CurveRows<double> p = random_points(6, 3);
  const CurveVector<double> knots = random_knots(6);
  CurveRows<float> f;
  catmull_rom<float>(p.cast<float>(), knots.cast<float>(), CatmullRomEnds::natural, f);
  EXPECT_LT((f.cast<double>() - segments(p, knots, CatmullRomEnds::natural)).cwiseAbs().maxCoeff(), 1e-5);
}

TEST(curves_catmull_rom, rejects_bad_input) {
  CurveRows<double> seg;
  EXPECT_THROW(catmull_rom<double>(random_points(1, 3), CurveVector<double>(), CatmullRomEnds::linear, seg),
               invalid_input);
  CurveVector<double> knots(3);
  knots << 0, 1, 0.5;
  EXPECT_THROW(catmull_rom<double>(random_points(3, 3), knots, CatmullRomEnds::linear, seg), invalid_input);
  EXPECT_THROW(catmull_rom<double>(random_points(4, 3), knots, CatmullRomEnds::linear, seg), invalid_input);
  CurveRows<double> p = random_points(3, 3);
  p(1, 1) = NAN;
  EXPECT_THROW(catmull_rom<double>(p, CurveVector<double>(), CatmullRomEnds::linear, seg), invalid_input);
}
