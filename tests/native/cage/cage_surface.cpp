#include "marionette/cage/cage_surface.h"

#include <gtest/gtest.h>

#include <random>

#include "cage_testing.h"
#include "marionette/error.h"

using namespace marionette;
using namespace marionette::cage;
using namespace marionette::cage::testing;

// Columns Du, Dv and a normal of length sqrt|Du x Dv|, right-handed; zero
// normal (never NaN) where the tangents are parallel or vanish.
TEST(CageSurface, OffsetFrameIsTangentsAndAreaScaledNormal) {
  std::mt19937 gen(2);
  std::normal_distribution<double> g;
  for (int k = 0; k < 200; ++k) {
    Eigen::Vector3d du(g(gen), g(gen), g(gen)), dv(g(gen), g(gen), g(gen));
    if (k % 4 == 1) du.setZero();  // collapsed tangent
    if (k % 4 == 2) dv = 3 * du;   // parallel tangents
    if (k == 3) du.setZero(), dv.setZero();
    const Eigen::Matrix3d J = offset_frame(du, dv);
    ASSERT_TRUE(J.allFinite());
    EXPECT_EQ(J.col(0), du);
    EXPECT_EQ(J.col(1), dv);
    const double area = du.cross(dv).norm();
    if (k % 4 == 1 || k % 4 == 2 || k == 3) {
      EXPECT_LT(J.col(2).norm(), 1e-7);  // degenerate: (numerically) no normal
      continue;
    }
    EXPECT_NEAR(J.col(2).squaredNorm(), area, 1e-12 * (1 + area));
    EXPECT_NEAR(J.col(2).dot(du), 0.0, 1e-12 * (1 + du.squaredNorm()));
    EXPECT_NEAR(J.col(2).dot(dv), 0.0, 1e-12 * (1 + dv.squaredNorm()));
    {
      EXPECT_NEAR(J.determinant(), std::pow(area, 1.5), 1e-9 * (1 + std::pow(area, 1.5)));
      // A similarity x -> s R x scales the frame's columns by s (the normal too).
      const Eigen::Matrix3d R = random_rotation(gen);
      const double scale = 0.3 + std::abs(g(gen));
      EXPECT_LT((offset_frame(scale * R * du, scale * R * dv) - scale * R * J).norm(), 1e-12 * (1 + J.norm()));
    }
  }
}

// Derivatives against central differences, on the cube's Gregory patches too.
TEST(CageSurface, DerivativesMatchFiniteDifferences) {
  const auto cage = cube();
  const CageSurface s(cage.family(), cage.points);
  std::mt19937 gen(4);
  std::uniform_real_distribution<double> unit(0.05, 0.95);
  const double h = 1e-6;
  for (int f = 0; f < s.family().num_faces(); ++f)
    for (int k = 0; k < 20; ++k) {
      const double u = unit(gen), v = unit(gen);
      Eigen::Vector3d p, du, dv, a, b, x;
      s.evaluate(f, u, v, p, du, dv);
      s.evaluate(f, u + h, v, a, x, x);
      s.evaluate(f, u - h, v, b, x, x);
      EXPECT_LT((du - (a - b) / (2 * h)).norm(), 1e-5);
      s.evaluate(f, u, v + h, a, x, x);
      s.evaluate(f, u, v - h, b, x, x);
      EXPECT_LT((dv - (a - b) / (2 * h)).norm(), 1e-5);
      // Second derivatives against differences of the first ones.
      Eigen::Vector3d q, qu, qv, quu, quv, qvv, au, av, bu, bv;
      s.evaluate(f, u, v, q, qu, qv, quu, quv, qvv);
      EXPECT_EQ(q, p);
      s.evaluate(f, u + h, v, x, au, av);
      s.evaluate(f, u - h, v, x, bu, bv);
      EXPECT_LT((quu - (au - bu) / (2 * h)).norm(), 1e-4);
      EXPECT_LT((quv - (av - bv) / (2 * h)).norm(), 1e-4);
      s.evaluate(f, u, v + h, x, au, av);
      s.evaluate(f, u, v - h, x, bu, bv);
      EXPECT_LT((qvv - (av - bv) / (2 * h)).norm(), 1e-4);
      // The cube's limit surface lies strictly inside the cube, symmetric.
      EXPECT_LT(p.cwiseAbs().maxCoeff(), 1.0);
    }
}

TEST(CageSurface, BatchMatchesSingleAndBadInputThrows) {
  const auto cage = cube();
  CageSurface s(cage.family(), cage.points);
  Eigen::VectorXi faces(3);
  faces << 0, 3, 5;
  Params uv(3, 2);
  uv << 0.1, 0.2, 0.5, 0.5, 1, 0;
  Rows3<double> P, Du, Dv;
  s.evaluate(faces, uv, P, Du, Dv);
  for (int k = 0; k < 3; ++k) {
    Eigen::Vector3d p, du, dv;
    s.evaluate(faces[k], uv(k, 0), uv(k, 1), p, du, dv);
    EXPECT_EQ(P.row(k), p.transpose());
    EXPECT_EQ(Du.row(k), du.transpose());
  }
  faces[1] = 6;
  EXPECT_THROW(s.evaluate(faces, uv, P, Du, Dv), invalid_input);
  EXPECT_THROW(s.set_controls(Rows3<double>::Zero(7, 3)), invalid_input);
  Rows3<double> bad = cage.points;
  bad(2, 1) = NAN;
  EXPECT_THROW(s.set_controls(bad), invalid_input);
  EXPECT_THROW(CageSurface(nullptr, cage.points), invalid_input);
}
