#include "marionette/math/bezier_patch.h"

#include <gtest/gtest.h>

#include <cmath>

#include "interpolation_testing.h"
#include "marionette/error.h"

using namespace marionette;
using namespace marionette::testing;

namespace {

struct Frame {
  Points p, du, dv, duv, n;
};

Frame evaluate(const Points& control, int m, int n, const Params& uv) {
  const Eigen::Index count = uv.rows();
  Frame f{Points(count, 3), Points(count, 3), Points(count, 3), Points(count, 3), Points(count, 3)};
  bezier_patch<double>(control, m, n, uv, f.p, f.du, f.dv, f.duv, f.n);
  return f;
}

Eigen::RowVector3d point(const Points& control, int m, int n, double u, double v) {
  Points p(1, 3);
  bezier_patch<double>(control, m, n, Params(Eigen::RowVector2d(u, v)), p);
  return p.row(0);
}

// The defining double sum with binomials and powers, written out independently.
Eigen::RowVector3d bernstein_sum(const Points& control, int m, int n, double u, double v) {
  auto B = [](int deg, int i, double s) {
    return std::tgamma(deg + 1.0) / (std::tgamma(i + 1.0) * std::tgamma(deg - i + 1.0)) * std::pow(s, i) *
           std::pow(1 - s, deg - i);
  };
  Eigen::RowVector3d f = Eigen::RowVector3d::Zero();
  for (int i = 0; i <= m; ++i)
    for (int j = 0; j <= n; ++j) f += control.row(i * (n + 1) + j) * B(m, i, u) * B(n, j, v);
  return f;
}

const int degrees[][2] = {{3, 3}, {1, 1}, {2, 5}, {4, 1}, {6, 6}};

}  // namespace

TEST(bezier_patch, matches_the_bernstein_sum) {
  std::mt19937 gen(21);
  for (const auto& d : degrees) {
    const Points control = random_points(gen, (d[0] + 1) * (d[1] + 1));
    const Params uv = random_params(gen, 200, -0.25, 1.25);
    Points p(uv.rows(), 3);
    bezier_patch<double>(control, d[0], d[1], uv, p);
    for (int k = 0; k < uv.rows(); ++k)
      EXPECT_LT((p.row(k) - bernstein_sum(control, d[0], d[1], uv(k, 0), uv(k, 1))).norm(), 1e-13);
    EXPECT_EQ(evaluate(control, d[0], d[1], uv).p, p);  // both overloads give the same positions
  }
}

TEST(bezier_patch, derivatives_match_central_differences) {
  std::mt19937 gen(22);
  const double h = 1e-5;
  for (const auto& d : degrees) {
    const int m = d[0], n = d[1];
    const Points control = random_points(gen, (m + 1) * (n + 1));
    const Params uv = random_params(gen, 100);
    const Frame f = evaluate(control, m, n, uv);
    for (int k = 0; k < uv.rows(); ++k) {
      const double u = uv(k, 0), v = uv(k, 1);
      auto P = [&](double a, double b) { return point(control, m, n, a, b); };
      const Eigen::RowVector3d du = (P(u + h, v) - P(u - h, v)) / (2 * h);
      const Eigen::RowVector3d dv = (P(u, v + h) - P(u, v - h)) / (2 * h);
      const Eigen::RowVector3d duv =
          (P(u + h, v + h) - P(u + h, v - h) - P(u - h, v + h) + P(u - h, v - h)) / (4 * h * h);
      const double scale = 1.0 + m * n;
      EXPECT_LT((f.du.row(k) - du).norm(), 1e-8 * scale);
      EXPECT_LT((f.dv.row(k) - dv).norm(), 1e-8 * scale);
      EXPECT_LT((f.duv.row(k) - duv).norm(), 1e-4 * scale);
      const Eigen::RowVector3d normal = f.du.row(k).cross(f.dv.row(k)).normalized();
      EXPECT_LT((f.n.row(k) - normal).norm(), 1e-12);
    }
  }
}

TEST(bezier_patch, bicubic_corners_tangents_and_twists) {
  std::mt19937 gen(23);
  for (int trial = 0; trial < 20; ++trial) {
    const Points c = random_points(gen, 16);
    auto b = [&](int i, int j) -> Eigen::RowVector3d { return c.row(4 * i + j); };
    Params corners(4, 2);
    corners << 0, 0, 1, 0, 0, 1, 1, 1;
    const Frame f = evaluate(c, 3, 3, corners);
    const double tol = 1e-13;
    // f(i, j) = b_{3i, 3j}
    EXPECT_LT((f.p.row(0) - b(0, 0)).norm(), tol);
    EXPECT_LT((f.p.row(1) - b(3, 0)).norm(), tol);
    EXPECT_LT((f.p.row(2) - b(0, 3)).norm(), tol);
    EXPECT_LT((f.p.row(3) - b(3, 3)).norm(), tol);
    // df/du
    EXPECT_LT((f.du.row(0) - 3 * (b(1, 0) - b(0, 0))).norm(), tol);
    EXPECT_LT((f.du.row(1) - 3 * (b(3, 0) - b(2, 0))).norm(), tol);
    EXPECT_LT((f.du.row(2) - 3 * (b(1, 3) - b(0, 3))).norm(), tol);
    EXPECT_LT((f.du.row(3) - 3 * (b(3, 3) - b(2, 3))).norm(), tol);
    // df/dv
    EXPECT_LT((f.dv.row(0) - 3 * (b(0, 1) - b(0, 0))).norm(), tol);
    EXPECT_LT((f.dv.row(1) - 3 * (b(3, 1) - b(3, 0))).norm(), tol);
    EXPECT_LT((f.dv.row(2) - 3 * (b(0, 3) - b(0, 2))).norm(), tol);
    EXPECT_LT((f.dv.row(3) - 3 * (b(3, 3) - b(3, 2))).norm(), tol);
    // d2f/dudv: 9 times the corner's mixed difference (the notes' table is garbled here)
    EXPECT_LT((f.duv.row(0) - 9 * (b(0, 0) - b(0, 1) - b(1, 0) + b(1, 1))).norm(), 10 * tol);
    EXPECT_LT((f.duv.row(1) - 9 * (b(2, 0) - b(2, 1) - b(3, 0) + b(3, 1))).norm(), 10 * tol);
    EXPECT_LT((f.duv.row(2) - 9 * (b(0, 2) - b(0, 3) - b(1, 2) + b(1, 3))).norm(), 10 * tol);
    EXPECT_LT((f.duv.row(3) - 9 * (b(2, 2) - b(2, 3) - b(3, 2) + b(3, 3))).norm(), 10 * tol);
  }
}

TEST(bezier_patch, any_degree_corner_tangents_and_twist) {
  std::mt19937 gen(24);
  const int m = 2, n = 5;
  const Points c = random_points(gen, (m + 1) * (n + 1));
  auto b = [&](int i, int j) -> Eigen::RowVector3d { return c.row(i * (n + 1) + j); };
  const Frame f = evaluate(c, m, n, Params(Eigen::RowVector2d(0, 0)));
  EXPECT_LT((f.du.row(0) - m * (b(1, 0) - b(0, 0))).norm(), 1e-13);
  EXPECT_LT((f.dv.row(0) - n * (b(0, 1) - b(0, 0))).norm(), 1e-13);
  EXPECT_LT((f.duv.row(0) - m * n * (b(0, 0) - b(0, 1) - b(1, 0) + b(1, 1))).norm(), 1e-12);
}

TEST(bezier_patch, planar_grid_gives_a_planar_surface_with_constant_normal) {
  std::mt19937 gen(25);
  std::uniform_real_distribution<double> jitter(-0.05, 0.05);
  for (int trial = 0; trial < 10; ++trial) {
    const Eigen::RowVector3d origin = random_points(gen, 1).row(0);
    const Eigen::RowVector3d e1 = random_unit_vector(gen).transpose();
    const Eigen::RowVector3d e2 = e1.cross(random_unit_vector(gen).transpose()).normalized();
    Points c(16, 3);
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j)
        c.row(4 * i + j) = origin + (i / 3.0 + jitter(gen)) * e1 + (j / 3.0 + jitter(gen)) * e2;
    const Frame f = evaluate(c, 3, 3, random_params(gen, 300));
    const Eigen::RowVector3d normal = e1.cross(e2);
    for (int k = 0; k < f.p.rows(); ++k) {
      EXPECT_NEAR((f.p.row(k) - origin).dot(normal), 0.0, 1e-14);
      EXPECT_LT((f.n.row(k) - normal).norm(), 1e-13);
    }
  }
}

TEST(bezier_patch, affine_invariance) {
  std::mt19937 gen(26);
  for (const auto& d : degrees) {
    const int m = d[0], n = d[1];
    const Points c = random_points(gen, (m + 1) * (n + 1));
    const Eigen::Matrix3d A = Eigen::Matrix3d::Random() + 2 * Eigen::Matrix3d::Identity();
    const Eigen::RowVector3d t(3.0, -1.0, 0.5);
    const Points mapped = (c * A.transpose()).rowwise() + t;
    const Params uv = random_params(gen, 100, -0.5, 1.5);
    const Frame f = evaluate(c, m, n, uv), g = evaluate(mapped, m, n, uv);
    EXPECT_LT(((f.p * A.transpose()).rowwise() + t - g.p).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT((f.du * A.transpose() - g.du).cwiseAbs().maxCoeff(), 1e-11);
    EXPECT_LT((f.dv * A.transpose() - g.dv).cwiseAbs().maxCoeff(), 1e-11);
    EXPECT_LT((f.duv * A.transpose() - g.duv).cwiseAbs().maxCoeff(), 1e-10);
  }
}

TEST(bezier_patch, collapsed_edges_get_the_limit_normal) {
  // Collapse each of the four edges of a random bicubic to one point in turn; the
  // normal on that edge must be the limit of the normals just inside it.
  std::mt19937 gen(27);
  const double e = 1e-7;
  for (int edge = 0; edge < 4; ++edge) {
    Points c = random_points(gen, 16);
    const Eigen::RowVector3d apex = c.row(0);
    for (int k = 0; k < 4; ++k) {
      const int i = edge == 0 ? k : edge == 1 ? k : edge == 2 ? 0 : 3;
      const int j = edge == 0 ? 0 : edge == 1 ? 3 : k;
      c.row(4 * i + j) = apex;  // edges: v = 0, v = 1, u = 0, u = 1
    }
    Params on(5, 2), inside(5, 2);
    for (int k = 0; k < 5; ++k) {
      const double s = 0.1 + 0.2 * k;
      const double fixed = edge % 2 ? 1.0 : 0.0, in = edge % 2 ? 1.0 - e : e;
      if (edge < 2) {
        on.row(k) << s, fixed;
        inside.row(k) << s, in;
      } else {
        on.row(k) << fixed, s;
        inside.row(k) << in, s;
      }
    }
    const Frame f = evaluate(c, 3, 3, on), g = evaluate(c, 3, 3, inside);
    for (int k = 0; k < 5; ++k) {
      EXPECT_LT((f.p.row(k) - apex).norm(), 1e-14);
      EXPECT_NEAR(f.n.row(k).norm(), 1.0, 1e-14) << "edge " << edge;
      EXPECT_LT((f.n.row(k) - g.n.row(k)).norm(), 1e-5) << "edge " << edge;
    }
  }
}

TEST(bezier_patch, undefined_normals_are_zero_not_nan) {
  std::mt19937 gen(28);
  // Every control point equal: a point, no tangent plane anywhere.
  const Points same = Points::Constant(16, 3, 0.7);
  const Frame f = evaluate(same, 3, 3, random_params(gen, 50));
  EXPECT_TRUE(f.n.allFinite());
  EXPECT_EQ(f.n.cwiseAbs().maxCoeff(), 0.0);
  // A corner whose two tangents are parallel: no unique limit there, but a normal nearby.
  Points c = random_points(gen, 16);
  c.row(4) = c.row(0) + Eigen::RowVector3d(1, 2, 3);  // b10
  c.row(1) = c.row(0) - Eigen::RowVector3d(2, 4, 6);  // b01
  const Frame g = evaluate(c, 3, 3, Params(Eigen::RowVector2d(0, 0)));
  EXPECT_EQ(g.n.row(0), Eigen::RowVector3d::Zero());
}

TEST(bezier_patch, float_agrees_with_double) {
  std::mt19937 gen(29);
  const Points c = random_points(gen, 16);
  const Params uv = random_params(gen, 200);
  using PointsF = Eigen::Matrix<float, Eigen::Dynamic, 3, Eigen::RowMajor>;
  const Eigen::Matrix<float, Eigen::Dynamic, 2, Eigen::RowMajor> uvf = uv.cast<float>();
  PointsF p(200, 3), du(200, 3), dv(200, 3), duv(200, 3), nf(200, 3);
  bezier_patch<float>(c.cast<float>(), 3, 3, uvf, p, du, dv, duv, nf);
  const Frame f = evaluate(c.cast<float>().cast<double>(), 3, 3, uvf.cast<double>());
  EXPECT_LT((p.cast<double>() - f.p).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_LT((duv.cast<double>() - f.duv).cwiseAbs().maxCoeff(), 1e-4);
  EXPECT_LT((nf.cast<double>() - f.n).cwiseAbs().maxCoeff(), 1e-4);
}

TEST(bezier_patch, rejects_bad_input) {
  const Points c = Points::Zero(16, 3);
  const Params uv = Params::Constant(1, 2, 0.5);
  Points p(1, 3);
  EXPECT_THROW(bezier_patch<double>(c, 3, 2, uv, p), invalid_input);             // 16 points for 12
  EXPECT_THROW(bezier_patch<double>(c.topRows(4), 0, 3, uv, p), invalid_input);  // degree 0
  EXPECT_THROW(bezier_patch<double>(Points::Zero(42 * 42, 3), 41, 41, uv, p), invalid_input);
  Params nan = uv;
  nan(0, 1) = NAN;
  EXPECT_THROW(bezier_patch<double>(c, 3, 3, nan, p), invalid_input);
  Points wrong(2, 3);
  EXPECT_THROW(bezier_patch<double>(c, 3, 3, uv, wrong), invalid_input);
}
