#include "marionette/cage/cage_deform.h"

#include <gtest/gtest.h>

#include <random>
#include <set>

#include "cage_testing.h"
#include "marionette/error.h"
#include "marionette/cage/bezier_family.h"

using namespace marionette;
using namespace marionette::cage;
using namespace marionette::cage::testing;

namespace {

Rows3<float> deform(const std::shared_ptr<const SurfaceFamily>& fam, const CageBinding& b, const Rows3<double>& controls) {
  Rows3<float> out(b.faces.size(), 3);
  cage_deform(CageSurface(fam, controls), b, {}, out);
  return out;
}

double max_error(const Rows3<float>& a, const Rows3<double>& b) { return (a.cast<double>() - b).cwiseAbs().maxCoeff(); }

Rows3<double> rigid(const Rows3<double>& p, const Eigen::Matrix3d& R, const Eigen::Vector3d& t) {
  return ((p * R.transpose()).rowwise() + t.transpose()).eval();
}

Rows3<double> bezier_sheet(int patches, unsigned seed) {  // patches side by side, bumpy
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> bump(-0.3, 0.3);
  Rows3<double> c(16 * patches, 3);
  for (int f = 0; f < patches; ++f)
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j) c.row(16 * f + 4 * i + j) << f + i / 3.0, j / 3.0, bump(gen);
  return c;
}

}  // namespace

TEST(CageDeform, IdentityAndRigidMotion) {
  std::mt19937 gen(21);
  for (const auto& cage : {cube(), torus(7, 5, 0.1, 2), mixed_sheet()}) {
    const auto fam = cage.family();
    const CageSurface rest(fam, cage.points);
    const Rows3<double> mesh = points_near(rest, 400, 0.25, 5);
    const CageBinding b = cage_bind(rest, mesh);
    EXPECT_LT(max_error(deform(fam, b, cage.points), mesh), 1e-5);
    const Eigen::Matrix3d R = random_rotation(gen);
    const Eigen::Vector3d t(0.5, -2, 1);
    EXPECT_LT(max_error(deform(fam, b, rigid(cage.points, R, t)), rigid(mesh, R, t)), 1e-5);
    // A uniform scale too: offsets scale with the cage (the normal by sqrt of the area change).
    EXPECT_LT(max_error(deform(fam, b, rigid(cage.points, 1.7 * R, t)), rigid(mesh, 1.7 * R, t)), 2e-5);
  }
}

TEST(CageDeform, BezierIdentityAndRigidMotion) {
  const Rows3<double> controls = bezier_sheet(3, 4);
  const auto fam = std::make_shared<BezierFamily>(3);
  const CageSurface rest(fam, controls);
  const Rows3<double> mesh = points_near(rest, 300, 0.2, 6);
  const CageBinding b = cage_bind(rest, mesh);
  EXPECT_LT(max_error(deform(fam, b, controls), mesh), 1e-5);
  std::mt19937 gen(8);
  const Eigen::Matrix3d R = random_rotation(gen);
  const Eigen::Vector3d t(3, 1, -1);
  EXPECT_LT(max_error(deform(fam, b, rigid(controls, R, t)), rigid(mesh, R, t)), 1e-5);
}

TEST(CageDeform, SurfacePointsStayOnTheSurface) {
  const auto cage = torus(6, 6, 0.05, 9);
  const auto fam = cage.family();
  const CageSurface rest(fam, cage.points);
  const Rows3<double> on = points_near(rest, 200, 0.0, 12);
  const CageBinding b = cage_bind(rest, on);
  std::mt19937 gen(1);
  std::normal_distribution<double> g(0, 0.3);
  Rows3<double> moved = cage.points;
  for (Eigen::Index r = 0; r < moved.rows(); ++r) moved.row(r) += Eigen::RowVector3d(g(gen), g(gen), g(gen));
  const CageSurface after(fam, moved);
  const Rows3<float> out = deform(fam, b, moved);
  const CageBinding again = cage_bind(after, out.cast<double>());  // distance to the moved surface
  for (int k = 0; k < out.rows(); ++k) EXPECT_LT(again.offsets.row(k).norm(), 1e-5);
}

// Catmull-Clark support: a vertex influences the limit on the faces that share
// a vertex with a face around it (its two-ring of faces).
TEST(CageDeform, MovingOneVertexOnlyMovesItsSupport) {
  const auto cage = torus(10, 8, 0.05, 5);
  const auto fam = cage.family();
  const CageSurface rest(fam, cage.points);
  const Rows3<double> mesh = points_near(rest, 2000, 0.2, 13);
  const CageBinding b = cage_bind(rest, mesh);
  const int moved_vertex = 3 * 8 + 4;
  std::set<int> ring1, support;  // vertices of faces around the vertex; faces touching them
  for (int f = 0; f < fam->num_faces(); ++f)
    for (int c = 0; c < 4; ++c)
      if (cage.verts[4 * f + c] == moved_vertex)
        for (int d = 0; d < 4; ++d) ring1.insert(cage.verts[4 * f + d]);
  for (int f = 0; f < fam->num_faces(); ++f)
    for (int c = 0; c < 4; ++c)
      if (ring1.count(cage.verts[4 * f + c])) support.insert(f);
  Rows3<double> moved = cage.points;
  moved.row(moved_vertex) += Eigen::RowVector3d(0.4, -0.3, 0.5);
  const Rows3<float> a = deform(fam, b, cage.points), c = deform(fam, b, moved);
  int inside_moved = 0;
  for (int k = 0; k < mesh.rows(); ++k) {
    const bool in = support.count(fam->base_face(b.faces[k])) > 0;
    if (!in) {
      EXPECT_EQ(a.row(k), c.row(k)) << k;
    }
    inside_moved += in && (a.row(k) - c.row(k)).norm() > 1e-4;
  }
  EXPECT_GT(inside_moved, 50);
}

// Points just either side of a face edge deform to nearby points.
TEST(CageDeform, NoSeamsAcrossFaceEdges) {
  const auto cage = cube();
  const auto fam = cage.family();
  const CageSurface rest(fam, cage.points);
  std::mt19937 gen(3);
  std::uniform_real_distribution<double> unit(0, 1);
  Rows3<double> mesh(400, 3);
  for (int k = 0; k < 200; ++k) {  // pairs straddling edge u = 1 of a face
    Eigen::Vector3d P, Du, Dv;
    rest.evaluate(k % 6, 1.0, unit(gen), P, Du, Dv);
    const Eigen::Vector3d n = Du.cross(Dv).normalized(), side = Du.normalized() * 1e-4;
    mesh.row(2 * k) = (P + 0.2 * n - side).transpose();
    mesh.row(2 * k + 1) = (P + 0.2 * n + side).transpose();
  }
  const CageBinding b = cage_bind(rest, mesh);
  Rows3<double> moved = cage.points;
  std::normal_distribution<double> g(0, 0.4);
  for (Eigen::Index r = 0; r < moved.rows(); ++r) moved.row(r) += Eigen::RowVector3d(g(gen), g(gen), g(gen));
  const Rows3<float> out = deform(fam, b, moved);
  int crossings = 0;
  for (int k = 0; k < 200; ++k) {
    crossings += b.faces[2 * k] != b.faces[2 * k + 1];
    EXPECT_LT((out.row(2 * k) - out.row(2 * k + 1)).norm(), 2e-3) << k;
  }
  EXPECT_GT(crossings, 100);  // the pairs really bind to two faces
}

TEST(CageDeform, MismatchThrows) {
  const auto cage = cube();
  const auto fam = cage.family();
  const CageSurface rest(fam, cage.points);
  const CageBinding b = cage_bind(rest, points_near(rest, 10, 0.1, 1));
  Rows3<float> out(9, 3);
  EXPECT_THROW(cage_deform(rest, b, {}, out), invalid_input);
  const CageSurface other(std::make_shared<BezierFamily>(1), Rows3<double>::Zero(16, 3));
  Rows3<float> ok(10, 3);
  EXPECT_THROW(cage_deform(other, b, {}, ok), invalid_input);
  std::vector<SurfaceFamily::PatchRef> refs;
  EXPECT_THROW(cage_prepare(other.family(), b, refs), invalid_input);
  refs.resize(3);
  EXPECT_THROW(cage_deform(rest, b, refs, ok), invalid_input);
}

// Prepared patch lookups give the same points bit for bit; the displacement is
// base + w (p' - reference), and exactly base for an unmoved cage.
TEST(CageDeform, PreparedLookupsAndDisplacement) {
  for (const auto& cage : {torus(7, 5, 0.1, 3), mixed_sheet()}) {
    const auto fam = cage.family();
    const CageSurface rest(fam, cage.points);
    const Rows3<double> mesh = points_near(rest, 500, 0.3, 17);
    const CageBinding b = cage_bind(rest, mesh);
    std::vector<SurfaceFamily::PatchRef> refs;
    cage_prepare(*fam, b, refs);
    Rows3<double> moved = cage.points;
    moved.row(2) += Eigen::RowVector3d(0.3, -0.2, 0.4);
    const CageSurface now(fam, moved);
    Rows3<float> plain(mesh.rows(), 3), prepared(mesh.rows(), 3), reference(mesh.rows(), 3), out(mesh.rows(), 3);
    cage_deform(now, b, {}, plain);
    cage_deform(now, b, refs, prepared);
    EXPECT_EQ(plain, prepared);
    cage_deform(rest, b, refs, reference);
    Rows3<float> base = mesh.cast<float>();
    base.col(2).array() += 0.25f;  // e.g. a shape key above in the stack
    std::vector<float> w(size_t(mesh.rows()));
    for (size_t k = 0; k < w.size(); ++k) w[k] = float(k % 5) / 4;
    cage_displace(now, b, refs, base, reference, w.data(), out);
    for (Eigen::Index k = 0; k < mesh.rows(); ++k)
      EXPECT_LT((out.row(k) - (base.row(k) + w[size_t(k)] * (prepared.row(k) - reference.row(k)))).norm(), 1e-6);
    cage_displace(rest, b, refs, base, reference, nullptr, out);
    EXPECT_EQ(out, base);
  }
}
