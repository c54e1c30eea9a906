#include "marionette/cage/bezier_family.h"

#include <gtest/gtest.h>

#include <random>

#include "marionette/error.h"
#include "marionette/math/bezier_patch.h"

using namespace marionette;
using namespace marionette::cage;

// Against the library's general-degree Bezier patch (math/bezier_patch.h, a
// separate implementation) and the corner interpolation property.
TEST(BezierFamily, MatchesBezierPatchAndInterpolatesCorners) {
  std::mt19937 gen(11);
  std::normal_distribution<double> g;
  const int patches = 5;
  Rows3<double> controls(16 * patches, 3);
  for (Eigen::Index r = 0; r < controls.rows(); ++r) controls.row(r) << g(gen), g(gen), g(gen);
  const CageSurface s(std::make_shared<BezierFamily>(patches), controls);
  std::uniform_real_distribution<double> unit(0, 1);
  for (int f = 0; f < patches; ++f) {
    const PatchPoints<double> grid = controls.middleRows(16 * f, 16);
    PatchParams<double> uv(40, 2);
    for (int k = 0; k < 40; ++k) uv.row(k) << unit(gen), unit(gen);
    uv.topRows(4) << 0, 0, 1, 0, 0, 1, 1, 1;
    PatchPoints<double> P(40, 3), Du(40, 3), Dv(40, 3), Duv(40, 3), N(40, 3);
    bezier_patch<double>(grid, 3, 3, uv, P, Du, Dv, Duv, N);
    for (int k = 0; k < 40; ++k) {
      Eigen::Vector3d p, du, dv;
      s.evaluate(f, uv(k, 0), uv(k, 1), p, du, dv);
      EXPECT_LT((p - P.row(k).transpose()).norm(), 1e-12);
      EXPECT_LT((du - Du.row(k).transpose()).norm(), 1e-11);
      EXPECT_LT((dv - Dv.row(k).transpose()).norm(), 1e-11);
      Eigen::Vector3d q, qu, qv, quu, quv, qvv;
      s.evaluate(f, uv(k, 0), uv(k, 1), q, qu, qv, quu, quv, qvv);
      EXPECT_LT((quv - Duv.row(k).transpose()).norm(), 1e-10);
      // Cubic in u: d2/du2 is linear in u, so a central difference of Du is exact up to rounding.
      Eigen::Vector3d a, au, av, b, bu, bv;
      s.evaluate(f, uv(k, 0) + 1e-4, uv(k, 1), a, au, av);
      s.evaluate(f, uv(k, 0) - 1e-4, uv(k, 1), b, bu, bv);
      if (uv(k, 0) > 1e-4 && uv(k, 0) < 1 - 1e-4) {
        EXPECT_LT((quu - (au - bu) / 2e-4).norm(), 1e-7);
      }
      s.evaluate(f, uv(k, 0), uv(k, 1) + 1e-4, a, au, av);
      s.evaluate(f, uv(k, 0), uv(k, 1) - 1e-4, b, bu, bv);
      if (uv(k, 1) > 1e-4 && uv(k, 1) < 1 - 1e-4) {
        EXPECT_LT((qvv - (av - bv) / 2e-4).norm(), 1e-7);
      }
    }
    for (int c = 0; c < 4; ++c) {  // corner (u, v) = (i, j) is b_{3i, 3j}
      const int i = c & 1, j = c >> 1;
      Eigen::Vector3d p, du, dv;
      s.evaluate(f, i, j, p, du, dv);
      EXPECT_LT((p - controls.row(16 * f + 12 * i + 3 * j).transpose()).norm(), 1e-14);
      // The course notes' corner tangents and twist: Du = 3 (b10 - b00), Dv = 3 (b01 - b00),
      // Duv = 9 (b11 - b10 - b01 + b00), with the indices mirrored at the far corners.
      auto b = [&](int a, int c2) {
        const int r = i ? 3 - a : a, q = j ? 3 - c2 : c2;
        return Eigen::Vector3d(controls.row(16 * f + 4 * r + q).transpose());
      };
      const double su = i ? -1 : 1, sv = j ? -1 : 1;
      Eigen::Vector3d q, qu, qv, quu, quv, qvv;
      s.evaluate(f, i, j, q, qu, qv, quu, quv, qvv);
      EXPECT_LT((qu - su * 3 * (b(1, 0) - b(0, 0))).norm(), 1e-12);
      EXPECT_LT((qv - sv * 3 * (b(0, 1) - b(0, 0))).norm(), 1e-12);
      EXPECT_LT((quv - su * sv * 9 * (b(1, 1) - b(1, 0) - b(0, 1) + b(0, 0))).norm(), 1e-11);
    }
  }
}

TEST(BezierFamily, BadInputThrows) {
  EXPECT_THROW(BezierFamily(0), invalid_input);
  const auto fam = std::make_shared<BezierFamily>(2);
  EXPECT_THROW(CageSurface(fam, Rows3<double>::Zero(16, 3)), invalid_input);
  PatchBasis b;
  EXPECT_THROW(fam->basis(2, 0, 0, b), invalid_input);
}
