// fcurve_evaluate against closed forms: a Bezier segment with handles at 1/3 and
// 2/3 of it in time is the cubic Hermite of its end values and slopes (values and
// slopes); linear and constant segments; a time within 1e-4 of a key gives the
// key; constant and linear extrapolation; a handle longer in time than its
// segment acts as the same handle shortened to it; several channels; bad input.
#include "marionette/motion/fcurve_evaluate.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "marionette/error.h"

namespace {

using marionette::fcurve_evaluate;
using marionette::invalid_input;
using Keys = Eigen::Matrix<double, Eigen::Dynamic, 2, Eigen::RowMajor>;
using Matrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

struct Curves {
  std::vector<int> starts{0};
  std::vector<double> co, left, right;
  std::vector<int> ipo, ext;
  void key(double t, double y, double lt, double ly, double rt, double ry, int interpolation) {
    co.insert(co.end(), {t, y});
    left.insert(left.end(), {lt, ly});
    right.insert(right.end(), {rt, ry});
    ipo.push_back(interpolation);
  }
  void end_channel(int extrapolation) {
    starts.push_back(static_cast<int>(ipo.size()));
    ext.push_back(extrapolation);
  }
  void eval(const Eigen::VectorXd& t, Matrix& Y, Matrix& D) const {
    const Eigen::Index K = static_cast<Eigen::Index>(ipo.size());
    fcurve_evaluate(Eigen::Map<const Eigen::VectorXi>(starts.data(), starts.size()),
                    Eigen::Map<const Keys>(co.data(), K, 2), Eigen::Map<const Keys>(left.data(), K, 2),
                    Eigen::Map<const Keys>(right.data(), K, 2), Eigen::Map<const Eigen::VectorXi>(ipo.data(), K),
                    Eigen::Map<const Eigen::VectorXi>(ext.data(), ext.size()), t, Y, D);
  }
};

// Hermite key: value y, slope m, handles a third of the neighbouring segments away.
void hermite_key(Curves& c, double t, double y, double m, double h_before, double h_after) {
  c.key(t, y, t - h_before / 3, y - m * h_before / 3, t + h_after / 3, y + m * h_after / 3, 2);
}

double hermite(double p0, double m0, double p1, double m1, double h, double u) {
  return (2 * u * u * u - 3 * u * u + 1) * p0 + (u * u * u - 2 * u * u + u) * h * m0 + (-2 * u * u * u + 3 * u * u) * p1 +
         (u * u * u - u * u) * h * m1;
}

double hermite_slope(double p0, double m0, double p1, double m1, double h, double u) {
  return ((6 * u * u - 6 * u) * p0 + (3 * u * u - 4 * u + 1) * h * m0 + (-6 * u * u + 6 * u) * p1 +
          (3 * u * u - 2 * u) * h * m1) / h;
}

TEST(FcurveEvaluate, BezierWithThirdHandlesIsTheHermiteCubic) {
  Curves c;
  hermite_key(c, 2, 1.0, 0.5, 4, 4);
  hermite_key(c, 6, -2.0, -1.5, 4, 4);
  c.end_channel(0);
  Eigen::VectorXd t = Eigen::VectorXd::LinSpaced(41, 2.05, 5.95);
  Matrix Y, D;
  c.eval(t, Y, D);
  for (Eigen::Index s = 0; s < t.size(); ++s) {
    const double u = (t(s) - 2) / 4;
    EXPECT_NEAR(Y(s, 0), hermite(1, 0.5, -2, -1.5, 4, u), 1e-12);
    EXPECT_NEAR(D(s, 0), hermite_slope(1, 0.5, -2, -1.5, 4, u), 1e-9);
  }
}

TEST(FcurveEvaluate, LinearConstantAndOnTheKeys) {
  Curves c;
  c.key(0, 1, -1, 1, 1, 1, 1);  // linear to the next key
  c.key(2, 5, 1, 5, 3, 5, 0);   // constant to the next
  c.key(4, -3, 3, -3, 5, -3, 1);
  c.end_channel(0);
  Eigen::VectorXd t(6);
  t << 0.5, 1.5, 2.5, 3.99, 2.00005, -5;
  Matrix Y, D;
  c.eval(t, Y, D);
  EXPECT_NEAR(Y(0, 0), 2, 1e-14);
  EXPECT_NEAR(D(0, 0), 2, 1e-14);
  EXPECT_NEAR(Y(1, 0), 4, 1e-14);
  EXPECT_EQ(Y(2, 0), 5);
  EXPECT_EQ(D(2, 0), 0);
  EXPECT_EQ(Y(3, 0), 5);
  EXPECT_EQ(Y(4, 0), 5);   // within 1e-4 of the key at 2
  EXPECT_EQ(Y(5, 0), 1);   // constant extrapolation
}

TEST(FcurveEvaluate, LinearExtrapolationAlongHandlesOrSegments) {
  Curves c;  // Bezier ends: the end handles' slopes
  c.key(0, 1, -1, 0.5, 1, 1.5, 2);
  c.key(3, 2, 2, 2.25, 4, 1.75, 2);
  c.end_channel(1);
  c.key(0, 1, -1, 7, 1, 7, 1);  // linear ends: the end segments' slopes
  c.key(2, 3, 1, 3, 3, 3, 1);
  c.end_channel(1);
  Eigen::VectorXd t(2);
  t << -2, 5;
  Matrix Y, D;
  c.eval(t, Y, D);
  EXPECT_NEAR(Y(0, 0), 1 - 2 * 0.5, 1e-14);
  EXPECT_NEAR(D(0, 0), 0.5, 1e-14);
  EXPECT_NEAR(Y(1, 0), 2 - 2 * 0.25, 1e-14);
  EXPECT_NEAR(Y(0, 1), 1 - 2 * 1, 1e-14);
  EXPECT_NEAR(Y(1, 1), 3 + 3 * 1, 1e-14);
}

TEST(FcurveEvaluate, HandlesLongerThanTheSegmentActShortenedToIt) {
  Curves over, fixed;
  // right handle 3 long (kept), left handle of the next key 6 long on a segment of 4: scaled by 4 / 6
  over.key(0, 0, -1, 0, 3, 2, 2);
  over.key(4, 1, -2, -2, 5, 1, 2);
  over.end_channel(0);
  fixed.key(0, 0, -1, 0, 3, 2, 2);
  fixed.key(4, 1, 0, -1, 5, 1, 2);
  fixed.end_channel(0);
  Eigen::VectorXd t = Eigen::VectorXd::LinSpaced(17, 0.1, 3.9);
  Matrix Y1, D1, Y2, D2;
  over.eval(t, Y1, D1);
  fixed.eval(t, Y2, D2);
  EXPECT_LT((Y1 - Y2).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((D1 - D2).cwiseAbs().maxCoeff(), 1e-9);
  // x(u) = t solved on the (monotone) corrected cubic: de Casteljau at u = 0.5 is on the curve
  const double x = (0 + 3 * 3 + 3 * 0 + 4) / 8.0, y = (0 + 3 * 2 + 3 * -1 + 1) / 8.0;
  Eigen::VectorXd tx(1);
  tx << x;
  over.eval(tx, Y1, D1);
  EXPECT_NEAR(Y1(0, 0), y, 1e-12);
}

TEST(FcurveEvaluate, ChannelsAreIndependent) {
  Curves both, first, second;
  for (Curves* c : {&both, &first}) {
    hermite_key(*c, 1, 0, 1, 2, 2);
    hermite_key(*c, 3, 1, 0, 2, 2);
    c->end_channel(0);
  }
  for (Curves* c : {&both, &second}) {
    c->key(0, 2, -1, 2, 1, 2, 1);
    c->key(5, 7, 4, 7, 6, 7, 1);
    c->key(6, 0, 5, 0, 7, 0, 1);
    c->end_channel(1);
  }
  Eigen::VectorXd t = Eigen::VectorXd::LinSpaced(30, -1, 8);
  Matrix Y, D, Y1, D1, Y2, D2;
  both.eval(t, Y, D);
  first.eval(t, Y1, D1);
  second.eval(t, Y2, D2);
  EXPECT_EQ((Y.col(0) - Y1.col(0)).cwiseAbs().maxCoeff(), 0);
  EXPECT_EQ((Y.col(1) - Y2.col(0)).cwiseAbs().maxCoeff(), 0);
}

TEST(FcurveEvaluate, BadInput) {
  Curves c;
  c.key(0, 0, -1, 0, 1, 0, 2);
  c.key(1, 1, 0.5, 1, 1.5, 1, 2);
  c.end_channel(0);
  Matrix Y, D;
  Eigen::VectorXd t(1);
  t << 0.5;
  Curves easing = c;
  easing.ipo[0] = 3;  // SINE
  EXPECT_THROW(easing.eval(t, Y, D), invalid_input);
  Curves back = c;
  back.co[2] = -1;  // second key before the first
  EXPECT_THROW(back.eval(t, Y, D), invalid_input);
  Curves empty = c;
  empty.starts = {0, 0, 2};
  empty.ext = {0, 0};
  EXPECT_THROW(empty.eval(t, Y, D), invalid_input);
  t(0) = std::nan("");
  EXPECT_THROW(c.eval(t, Y, D), invalid_input);
}

}  // namespace
