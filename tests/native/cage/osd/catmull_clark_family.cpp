#include "marionette/cage/osd/catmull_clark_family.h"

#include <gtest/gtest.h>

#include <random>

#include "../cage_testing.h"
#include "marionette/error.h"

using namespace marionette;
using namespace marionette::cage;
using namespace marionette::cage::osd;
using namespace marionette::cage::testing;

namespace {

// Uniform cubic B-spline basis (1/6 form) and its derivative.
void bspline(double t, double b[4], double d[4]) {
  const double s = 1 - t;
  b[0] = s * s * s / 6;
  b[1] = (3 * t * t * t - 6 * t * t + 4) / 6;
  b[2] = (-3 * t * t * t + 3 * t * t + 3 * t + 1) / 6;
  b[3] = t * t * t / 6;
  d[0] = -s * s / 2;
  d[1] = (9 * t * t - 12 * t) / 6;
  d[2] = (-9 * t * t + 6 * t + 3) / 6;
  d[3] = t * t / 2;
}

}  // namespace

// On an all-valence-4 closed quad mesh the Catmull-Clark limit on face (i, j) is
// the uniform bicubic B-spline of the 4 x 4 control points around it.
TEST(CatmullClarkFamily, RegularFacesAreBicubicBSplines) {
  const int ni = 8, nj = 6;
  const auto cage = torus(ni, nj, 0.2, 7);
  const CageSurface surface(cage.family(), cage.points);
  ASSERT_EQ(surface.family().num_faces(), ni * nj);
  std::mt19937 gen(3);
  std::uniform_real_distribution<double> unit(0, 1);
  for (int k = 0; k < 300; ++k) {
    const int i = int(unit(gen) * ni) % ni, j = int(unit(gen) * nj) % nj;
    const double u = k < 4 ? double(k & 1) : unit(gen), v = k < 4 ? double(k >> 1) : unit(gen);
    double bu[4], du[4], bv[4], dv[4];
    bspline(u, bu, du);
    bspline(v, bv, dv);
    Eigen::Vector3d P = Eigen::Vector3d::Zero(), Du = P, Dv = P;
    for (int a = 0; a < 4; ++a)
      for (int b = 0; b < 4; ++b) {
        const int ii = (i + a - 1 + ni) % ni, jj = (j + b - 1 + nj) % nj;
        const Eigen::Vector3d q = cage.points.row(ii * nj + jj).transpose();
        P += bu[a] * bv[b] * q;
        Du += du[a] * bv[b] * q;
        Dv += bu[a] * dv[b] * q;
      }
    Eigen::Vector3d p, pu, pv;
    surface.evaluate(i * nj + j, u, v, p, pu, pv);
    EXPECT_LT((p - P).norm(), 1e-6) << "face " << i << "," << j << " uv " << u << " " << v;
    EXPECT_LT((pu - Du).norm(), 1e-6);
    EXPECT_LT((pv - Dv).norm(), 1e-6);
  }
}

TEST(CatmullClarkFamily, NgonsTrianglesBoundaryAndCreasesEvaluate) {
  const auto cage = mixed_sheet();
  const auto smooth = cage.family();
  // Ptex faces: 6 for the hexagon, 3 per triangle, 1 per quad.
  EXPECT_EQ(smooth->num_faces(), 6 + 3 + 3 + 1 + 1 + 1);
  EXPECT_EQ(smooth->base_face(0), 0);
  EXPECT_EQ(smooth->first_ptex_face(1), 6);
  EXPECT_EQ(smooth->base_face(smooth->num_faces() - 1), 5);
  const auto creased = cage.family({{{5, 6}}}, {blender_crease_sharpness(1.0)});
  const CageSurface a(smooth, cage.points), b(creased, cage.points);
  double change = 0;
  std::mt19937 gen(5);
  std::uniform_real_distribution<double> unit(0, 1);
  for (int f = 0; f < smooth->num_faces(); ++f)
    for (int k = 0; k < 20; ++k) {
      Eigen::Vector3d p, du, dv, q, qu, qv;
      const double u = unit(gen), v = unit(gen);
      a.evaluate(f, u, v, p, du, dv);
      b.evaluate(f, u, v, q, qu, qv);
      ASSERT_TRUE(p.allFinite() && du.allFinite() && dv.allFinite() && q.allFinite());
      EXPECT_GT(du.cross(dv).norm(), 1e-9);
      change = std::max(change, (p - q).norm());
    }
  EXPECT_GT(change, 1e-2);  // the infinitely sharp crease pulls the surface toward its edge
}

// A vertex sharpness (Blender's vertex crease) is OpenSubdiv's corner rule: an
// infinitely sharp vertex (sharpness 10, crease 1) keeps its control position
// on the limit surface; a semi-sharp one lands between that and the smooth
// limit. Vertex (i, j) of the torus is corner (u, v) = (0, 0) of face (i, j).
TEST(CatmullClarkFamily, VertexSharpnessPullsTheLimitToTheControlPoint) {
  const int ni = 8, nj = 6, i = 3, j = 2, k = i * nj + j;
  const auto cage = torus(ni, nj, 0.2, 11);
  const auto limit_at = [&](const std::vector<int>& corners, const std::vector<double>& sharpness) {
    const auto family = std::make_shared<CatmullClarkFamily>(int(cage.points.rows()), cage.sizes, cage.verts,
                                                             std::vector<std::array<int, 2>>{}, std::vector<double>{},
                                                             corners, sharpness);
    const CageSurface s(family, cage.points);
    Eigen::Vector3d p, du, dv;
    s.evaluate(k, 0.0, 0.0, p, du, dv);
    return p;
  };
  const Eigen::Vector3d control = cage.points.row(k).transpose();
  const Eigen::Vector3d smooth = limit_at({}, {});
  const Eigen::Vector3d sharp = limit_at({k}, {blender_crease_sharpness(1.0)});
  const Eigen::Vector3d semi = limit_at({k}, {blender_crease_sharpness(0.5)});
  EXPECT_GT((smooth - control).norm(), 1e-2);
  EXPECT_LT((sharp - control).norm(), 1e-9);
  const double along = (semi - smooth).dot(control - smooth) / (control - smooth).squaredNorm();
  EXPECT_GT(along, 0.05);
  EXPECT_LT(along, 0.95);
  // Local support: a sharp vertex on the far side of the torus changes nothing here.
  const int far = ((i + ni / 2) % ni) * nj + (j + nj / 2) % nj;
  EXPECT_LT((limit_at({far}, {blender_crease_sharpness(1.0)}) - smooth).norm(), 1e-12);
}

TEST(CatmullClarkFamily, BoundaryCornerIsInterpolatedWhenKept) {
  const auto cage = mixed_sheet();
  const CageSurface s(cage.family(), cage.points);
  // Quad (4, 5, 9, 8) is ptex face 12; its vertex 8, a valence-2 boundary
  // corner, is at (u, v) = (0, 1) (u along the first edge, v along the last).
  Eigen::Vector3d p, du, dv;
  s.evaluate(12, 0.0, 1.0, p, du, dv);
  EXPECT_LT((p - cage.points.row(8).transpose()).norm(), 1e-9);
}

TEST(CatmullClarkFamily, BadTopologyThrows) {
  const auto c = cube();
  auto make = [&](int nv, std::vector<int> sizes, std::vector<int> verts) {
    return CatmullClarkFamily(nv, sizes, verts);
  };
  EXPECT_THROW(make(0, {}, {}), invalid_input);
  EXPECT_THROW(make(8, c.sizes, {0, 1, 2}), invalid_input);                 // sizes vs indices
  EXPECT_THROW(make(4, {4}, {0, 1, 2, 4}), invalid_input);                  // index out of range
  EXPECT_THROW(make(4, {4}, {0, 1, 1, 3}), invalid_input);                  // repeated vertex
  EXPECT_THROW(make(3, {2, 1}, {0, 1, 2}), invalid_input);                  // face of 2
  EXPECT_THROW(make(6, {3, 3, 3}, {0, 1, 2, 1, 0, 3, 0, 1, 4}), invalid_input);  // edge of 3 faces
  EXPECT_THROW(make(5, {3, 3}, {0, 1, 2, 0, 3, 4}), invalid_input);         // bow-tie vertex
  EXPECT_THROW(CatmullClarkFamily(8, c.sizes, c.verts, {{{0, 7}}}, {1.0}), invalid_input);  // not an edge
  EXPECT_THROW(CatmullClarkFamily(8, c.sizes, c.verts, {{{0, 1}}}, {NAN}), invalid_input);
  EXPECT_THROW(CatmullClarkFamily(8, c.sizes, c.verts, {{{0, 1}}}, {}), invalid_input);
  CatmullClarkOptions o;
  o.isolation = 0;
  EXPECT_THROW(CatmullClarkFamily(8, c.sizes, c.verts, {}, {}, {}, {}, o), invalid_input);
  EXPECT_THROW(CatmullClarkFamily(8, c.sizes, c.verts, {}, {}, {8}, {1.0}), invalid_input);  // no vertex 8
  EXPECT_THROW(CatmullClarkFamily(8, c.sizes, c.verts, {}, {}, {0}, {-1.0}), invalid_input);
  EXPECT_THROW(CatmullClarkFamily(8, c.sizes, c.verts, {}, {}, {0}, {}), invalid_input);
  PatchBasis b;
  EXPECT_THROW(c.family()->basis(6, 0.5, 0.5, b), invalid_input);
}
