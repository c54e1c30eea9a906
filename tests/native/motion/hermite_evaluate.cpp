// hermite_evaluate against closed forms: values at the knots, the slopes by a
// central difference, a cubic's own values and slopes giving back the cubic
// between the knots, the Bezier form with handles at 1/3 and 2/3 (de Casteljau
// here) giving the same curve, constant extrapolation; bad input.
#include "marionette/motion/hermite_evaluate.h"

#include <gtest/gtest.h>

#include <cmath>

#include "marionette/error.h"

namespace {

using marionette::hermite_evaluate;
using marionette::invalid_input;
using Matrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

struct Curve {
  Eigen::VectorXd knots;
  Matrix values, slopes;
};

Curve example() {
  Curve c;
  c.knots.resize(4);
  c.knots << 1, 4, 10, 11.5;
  c.values.resize(4, 2);
  c.values << 0, 1, 2, -1, 0.5, 3, -1, 0;
  c.slopes.resize(4, 2);
  c.slopes << 1, 0, -0.5, 2, 0.25, -1, 0, 4;
  return c;
}

TEST(HermiteEvaluate, InterpolatesValuesAndSlopes) {
  const Curve c = example();
  Matrix Y;
  hermite_evaluate(c.knots, c.values, c.slopes, c.knots, Y);
  EXPECT_LT((Y - c.values).cwiseAbs().maxCoeff(), 1e-14);
  // Interior knots are C1: one-sided second-order differences from both sides give the slope.
  const double e = 1e-4;
  for (int i = 1; i < 3; ++i)
    for (double side : {-1.0, 1.0}) {
      Eigen::VectorXd t(3);
      t << c.knots(i), c.knots(i) + side * e, c.knots(i) + side * 2 * e;
      hermite_evaluate(c.knots, c.values, c.slopes, t, Y);
      const Matrix d = side * (-3 * Y.row(0) + 4 * Y.row(1) - Y.row(2)) / (2 * e);
      EXPECT_LT((d - c.slopes.row(i)).cwiseAbs().maxCoeff(), 1e-6);
    }
}

TEST(HermiteEvaluate, ReproducesACubicFromItsValuesAndSlopes) {
  auto f = [](double x) { return 2 - x + 0.3 * x * x - 0.02 * x * x * x; };
  auto df = [](double x) { return -1 + 0.6 * x - 0.06 * x * x; };
  Curve c = example();
  for (int i = 0; i < 4; ++i) {
    c.values(i, 0) = f(c.knots(i));
    c.slopes(i, 0) = df(c.knots(i));
  }
  const Eigen::VectorXd t = Eigen::VectorXd::LinSpaced(200, 1, 11.5);
  Matrix Y;
  hermite_evaluate(c.knots, c.values, c.slopes, t, Y);
  for (Eigen::Index r = 0; r < t.size(); ++r) EXPECT_NEAR(Y(r, 0), f(t(r)), 1e-12);
}

TEST(HermiteEvaluate, EqualsTheBezierWithHandlesAtThirds) {
  const Curve c = example();
  for (int i = 0; i < 3; ++i) {
    const double k0 = c.knots(i), k1 = c.knots(i + 1), h = k1 - k0;
    for (double s : {0.1, 0.35, 0.5, 0.8}) {
      // x(s) is linear when the handles sit at 1/3 and 2/3: x = k0 + s h.
      const double p0 = c.values(i, 1), p1 = p0 + c.slopes(i, 1) * h / 3;
      const double p3 = c.values(i + 1, 1), p2 = p3 - c.slopes(i + 1, 1) * h / 3;
      const double a = p0 + s * (p1 - p0), b = p1 + s * (p2 - p1), d = p2 + s * (p3 - p2);
      const double ab = a + s * (b - a), bd = b + s * (d - b), y = ab + s * (bd - ab);
      Eigen::VectorXd t(1);
      t << k0 + s * h;
      Matrix Y;
      hermite_evaluate(c.knots, c.values, c.slopes, t, Y);
      EXPECT_NEAR(Y(0, 1), y, 1e-13);
    }
  }
}

TEST(HermiteEvaluate, HoldsTheEndValuesOutside) {
  const Curve c = example();
  Eigen::VectorXd t(2);
  t << -5, 40;
  Matrix Y;
  hermite_evaluate(c.knots, c.values, c.slopes, t, Y);
  EXPECT_EQ(Y(0, 0), c.values(0, 0));
  EXPECT_EQ(Y(1, 1), c.values(3, 1));
}

TEST(HermiteEvaluate, RejectsBadInput) {
  Curve c = example();
  Matrix Y;
  Eigen::VectorXd t(1);
  t << 2;
  EXPECT_THROW(hermite_evaluate(c.knots, c.values, c.slopes.topRows(3), t, Y), invalid_input);
  EXPECT_THROW(hermite_evaluate(c.knots.head(1), c.values.topRows(1), c.slopes.topRows(1), t, Y), invalid_input);
  t(0) = std::nan("");
  EXPECT_THROW(hermite_evaluate(c.knots, c.values, c.slopes, t, Y), invalid_input);
  t(0) = 2;
  c.knots(2) = 3;
  EXPECT_THROW(hermite_evaluate(c.knots, c.values, c.slopes, t, Y), invalid_input);
}

}  // namespace
