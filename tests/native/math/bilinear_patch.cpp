#include "marionette/math/bilinear_patch.h"

#include <gtest/gtest.h>

#include "interpolation_testing.h"
#include "marionette/error.h"
#include "marionette/math/bezier_patch.h"

using namespace marionette;
using namespace marionette::testing;

namespace {

struct Frame {
  Points p, du, dv, duv, n;
  explicit Frame(Eigen::Index count) : p(count, 3), du(count, 3), dv(count, 3), duv(count, 3), n(count, 3) {}
};

Frame bilinear(const Points& corners, const Params& uv) {
  Frame f(uv.rows());
  bilinear_patch<double>(corners, uv, f.p, f.du, f.dv, f.duv, f.n);
  return f;
}

// One degree elevation along the first grid index: (k+1) x cols -> (k+2) x cols,
// c_i = i/(k+1) b_{i-1} + (1 - i/(k+1)) b_i.
Points elevate_rows(const Points& b, int k, int cols) {
  Points c((k + 2) * cols, 3);
  for (int i = 0; i <= k + 1; ++i)
    for (int j = 0; j < cols; ++j) {
      const double a = double(i) / (k + 1);
      c.row(i * cols + j).setZero();
      if (i > 0) c.row(i * cols + j) += a * b.row((i - 1) * cols + j);
      if (i <= k) c.row(i * cols + j) += (1 - a) * b.row(i * cols + j);
    }
  return c;
}

// The transpose of a rows x cols grid of points.
Points transpose_grid(const Points& b, int rows, int cols) {
  Points t(rows * cols, 3);
  for (int i = 0; i < rows; ++i)
    for (int j = 0; j < cols; ++j) t.row(j * rows + i) = b.row(i * cols + j);
  return t;
}

}  // namespace

TEST(bilinear_patch, matches_the_notes_formula_and_its_derivatives) {
  std::mt19937 gen(31);
  for (int trial = 0; trial < 20; ++trial) {
    const Points c = random_points(gen, 4);
    const Eigen::RowVector3d p00 = c.row(0), p01 = c.row(1), p10 = c.row(2), p11 = c.row(3);
    const Params uv = random_params(gen, 100, -0.5, 1.5);
    const Frame f = bilinear(c, uv);
    Points positions_only(uv.rows(), 3);
    bilinear_patch<double>(c, uv, positions_only);
    EXPECT_EQ(positions_only, f.p);
    for (int k = 0; k < uv.rows(); ++k) {
      const double u = uv(k, 0), v = uv(k, 1);
      const Eigen::RowVector3d p =
          p00 * (1 - v) * (1 - u) + p01 * v * (1 - u) + p10 * (1 - v) * u + p11 * v * u;
      EXPECT_LT((f.p.row(k) - p).norm(), 1e-14);
      EXPECT_LT((f.du.row(k) - ((1 - v) * (p10 - p00) + v * (p11 - p01))).norm(), 1e-14);
      EXPECT_LT((f.dv.row(k) - ((1 - u) * (p01 - p00) + u * (p11 - p10))).norm(), 1e-14);
      EXPECT_LT((f.duv.row(k) - (p00 - p01 - p10 + p11)).norm(), 1e-14);
    }
  }
}

TEST(bilinear_patch, interpolates_its_corners) {
  std::mt19937 gen(32);
  const Points c = random_points(gen, 4);
  Params uv(4, 2);
  uv << 0, 0, 0, 1, 1, 0, 1, 1;  // the row order of the corners
  EXPECT_LT((bilinear(c, uv).p - c).cwiseAbs().maxCoeff(), 1e-15);
}

TEST(bilinear_patch, equals_the_bicubic_of_its_degree_elevated_grid) {
  std::mt19937 gen(33);
  for (int trial = 0; trial < 20; ++trial) {
    const Points c = random_points(gen, 4);
    // Elevate u (rows) 1 -> 2 -> 3, then v the same way on the transposed grid.
    Points g = elevate_rows(elevate_rows(c, 1, 2), 2, 2);                                       // 4 x 2
    g = transpose_grid(elevate_rows(elevate_rows(transpose_grid(g, 4, 2), 1, 4), 2, 4), 4, 4);  // 4 x 4
    const Params uv = random_params(gen, 100);
    const Frame f = bilinear(c, uv);
    Frame b(uv.rows());
    bezier_patch<double>(g, 3, 3, uv, b.p, b.du, b.dv, b.duv, b.n);
    EXPECT_LT((f.p - b.p).cwiseAbs().maxCoeff(), 1e-14);
    EXPECT_LT((f.du - b.du).cwiseAbs().maxCoeff(), 1e-13);
    EXPECT_LT((f.dv - b.dv).cwiseAbs().maxCoeff(), 1e-13);
    EXPECT_LT((f.duv - b.duv).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT((f.n - b.n).cwiseAbs().maxCoeff(), 1e-10);
  }
}

TEST(bilinear_patch, planar_quad_has_one_normal) {
  std::mt19937 gen(34);
  const Eigen::RowVector3d e1 = random_unit_vector(gen).transpose();
  const Eigen::RowVector3d e2 = e1.cross(random_unit_vector(gen).transpose()).normalized();
  Points c(4, 3);  // a convex quad p00, p01, p10, p11 in the plane of e1, e2
  c << 0.1 * e1 + 0.2 * e2, -0.1 * e1 + 1.1 * e2, 0.9 * e1 - 0.1 * e2, 1.2 * e1 + 0.8 * e2;
  const Frame f = bilinear(c, random_params(gen, 200));
  for (int k = 0; k < f.n.rows(); ++k) {
    EXPECT_LT((f.n.row(k) - e1.cross(e2)).norm(), 1e-14);
    EXPECT_NEAR(f.p.row(k).dot(e1.cross(e2)), 0.0, 1e-15);
  }
}

TEST(bilinear_patch, rejects_bad_input) {
  const Params uv = Params::Constant(1, 2, 0.5);
  Points p(1, 3);
  EXPECT_THROW(bilinear_patch<double>(Points::Zero(3, 3), uv, p), invalid_input);
  EXPECT_THROW(bilinear_patch<double>(Points::Zero(16, 3), uv, p), invalid_input);
  Points nan = Points::Zero(4, 3);
  nan(2, 2) = NAN;
  EXPECT_THROW(bilinear_patch<double>(nan, uv, p), invalid_input);
}
