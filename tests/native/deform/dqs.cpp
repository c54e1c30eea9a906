// DQS against closed forms (rest pose, one rigid map, uniform scale, one affine
// map, single-influence bones), invariants (radius under a half twist,
// antipodality, DQS = LBS for a shared rigid motion, distances to a bone), the
// Eigen::Quaternion reference (rigid and non-rigid), normals and bad input.
#include "marionette/deform/dqs.h"

#include <gtest/gtest.h>

#include <limits>

#include "marionette/deform/lbs.h"
#include "marionette/error.h"
#include "skin_testing.h"

namespace {

using marionette::DualQuatRows;
using marionette::dqs;
using marionette::invalid_input;
using marionette::StretchRows;
using namespace skin_testing;

template <typename T>
class Dqs : public KernelTest<T> {};
TYPED_TEST_SUITE(Dqs, Scalars);

template <typename T>
Rows3<T> run(const Rows3<T>& V, const SkinTransforms& M, const SkinInfluences& W) {
  return skinned<T>([](auto&&... a) { dqs<T>(a...); }, V, M, W);
}

TYPED_TEST(Dqs, RestPoseIsTheIdentity) {
  using T = TypeParam;
  std::mt19937 gen(20);
  const SkinInfluences W = random_influences(gen, 500, 9, 8).build(9);
  const Rows3<T> V = random_points<T>(gen, 500);
  EXPECT_LE(max_error<T>(run<T>(V, to_rows(std::vector<Mat4>(9, Mat4::Identity())), W), V.template cast<double>()),
            this->tol());
}

TYPED_TEST(Dqs, OneRigidMapForAllBonesIsThatMapAndEqualsLbs) {
  using T = TypeParam;
  std::mt19937 gen(21);
  for (int trial = 0; trial < 20; ++trial) {
    const Mat4 m = random_rigid(gen, 5);
    const SkinTransforms M = to_rows(std::vector<Mat4>(6, m));
    const SkinInfluences W = random_influences(gen, 300, 6, 8).build(6);
    const Rows3<T> V = random_points<T>(gen, 300);
    const Rows3<T> U = run<T>(V, M, W);
    Rows3<T> L(300, 3);
    marionette::lbs<T>(V, M, W, L);
    EXPECT_LE(max_error<T>(U, mapped<T>(V, m)), this->tol() * 4) << trial;
    EXPECT_LE(max_error<T>(U, L.template cast<double>()), this->tol() * 4) << trial;
  }
}

TYPED_TEST(Dqs, NonRigidBonesAllAlikeGiveTheirMap) {
  using T = TypeParam;
  std::mt19937 gen(22);
  for (int trial = 0; trial < 20; ++trial) {
    // Uniform scale alone, then with a rigid motion, then any affine map.
    Mat4 m = Mat4::Identity();
    m.topLeftCorner<3, 3>() *= uniform(gen, 0.2, 5);
    if (trial >= 5) m = random_rigid(gen) * m;
    if (trial >= 10) m = random_affine(gen, trial >= 17 ? 1e-6 : 0);
    const SkinInfluences W = random_influences(gen, 300, 5, 5).build(5);
    const Rows3<T> V = random_points<T>(gen, 300);
    EXPECT_LE(max_error<T>(run<T>(V, to_rows(std::vector<Mat4>(5, m)), W), mapped<T>(V, m)),
              this->tol() * 2 * (1 + m.norm()))
        << trial;
  }
}

TYPED_TEST(Dqs, SingleInfluenceVerticesFollowTheirBoneExactly) {
  using T = TypeParam;
  std::mt19937 gen(23);
  std::vector<Mat4> mats;
  for (int b = 0; b < 8; ++b) mats.push_back(b % 2 ? random_rigid(gen) : random_affine(gen));
  std::vector<std::vector<std::pair<int, float>>> rows;
  for (int v = 0; v < 400; ++v) rows.push_back({{v % 8, 0.3f}});
  const SkinInfluences W = from_rows(rows).build(8);
  const Rows3<T> V = random_points<T>(gen, 400);
  const Rows3<T> U = run<T>(V, to_rows(mats), W);
  for (int v = 0; v < 400; ++v)
    EXPECT_LE((row3<T>(U, v) - (mats[v % 8] * row3<T>(V, v).homogeneous()).template head<3>()).norm(), this->tol() * 20);
}

TYPED_TEST(Dqs, MatchesTheQuaternionReference) {
  using T = TypeParam;
  std::mt19937 gen(24);
  for (int trial = 0; trial < 12; ++trial) {
    const bool stretch = trial >= 6;
    const int bones = 2 + 6 * trial;
    std::vector<Mat4> mats;
    // Non-rigid trials keep det > 0 and conditioning for the eigen-decomposition polar.
    for (int b = 0; b < bones; ++b) mats.push_back(stretch && b % 2 ? random_affine(gen) : random_rigid(gen));
    const SkinTransforms M = to_rows(mats);
    RawInfluences raw = random_influences(gen, 4000, bones, 8);
    raw.weights.head(30).setZero();
    const SkinInfluences W = raw.build(bones);
    const Rows3<T> V = random_points<T>(gen, 4000);
    const Rows3<T> U = run<T>(V, M, W);
    for (Eigen::Index v = 0; v < V.rows(); ++v) {
      const Eigen::Vector3d want = reference_dqs(W, M, v, row3<T>(V, v), stretch);
      ASSERT_LE((row3<T>(U, v) - want).norm(),
                (std::is_same_v<T, float> ? 1e-4 : 1e-9) * (1 + want.norm()))
          << trial << " " << v;
    }
  }
}

TYPED_TEST(Dqs, AHalfTwistKeepsTheRadiusWhereLbsCollapses) {
  using T = TypeParam;
  const Cylinder c = cylinder(0.5, 4, 41, 24);
  const SkinInfluences W = c.raw.build(2);
  const double pi = std::acos(-1.0);
  // Bone 1 turns by pi about the cylinder's axis, about its own head at x = 2.
  const Mat4 twist = rigid(Eigen::Quaterniond::Identity(), Eigen::Vector3d(2, 0, 0)) *
                     rigid(Eigen::Quaterniond(Eigen::AngleAxisd(pi, Eigen::Vector3d::UnitX())), Eigen::Vector3d::Zero()) *
                     rigid(Eigen::Quaterniond::Identity(), Eigen::Vector3d(-2, 0, 0));
  const SkinTransforms M = to_rows({Mat4::Identity(), twist});
  const Rows3<T> V = c.V.cast<T>();
  const Rows3<T> D = run<T>(V, M, W);
  Rows3<T> L(V.rows(), 3);
  marionette::lbs<T>(V, M, W, L);
  double dqs_worst = 0, lbs_min = 1e9;
  for (Eigen::Index v = 0; v < V.rows(); ++v) {
    dqs_worst = std::max(dqs_worst, std::abs(D.row(v).template tail<2>().template cast<double>().norm() - c.radius));
    lbs_min = std::min(lbs_min, double(L.row(v).template tail<2>().norm()));
    EXPECT_NEAR(D(v, 0), V(v, 0), 1e-5);  // a twist about x keeps x
  }
  EXPECT_LE(dqs_worst, 0.02 * c.radius);
  EXPECT_LE(lbs_min, 0.01 * c.radius);  // the candy wrapper at mid-blend
}

TYPED_TEST(Dqs, TheSignOfEachDualQuaternionDoesNotMatter) {
  using T = TypeParam;
  std::mt19937 gen(25);
  for (int trial = 0; trial < 10; ++trial) {
    std::vector<Mat4> mats;
    for (int b = 0; b < 6; ++b) mats.push_back(trial % 2 ? random_affine(gen) : random_rigid(gen));
    const SkinTransforms M = to_rows(mats);
    DualQuatRows Q(6, 8);
    StretchRows S(6, 9);
    marionette::skin_dual_quaternions(M, Q, S);
    const SkinInfluences W = random_influences(gen, 500, 6, 6).build(6);
    const Rows3<T> V = random_points<T>(gen, 500), N = random_normals<T>(gen, 500);
    Rows3<T> U(500, 3), NU(500, 3), U2(500, 3), NU2(500, 3);
    dqs<T>(V, N, M, W, U, NU);
    dqs<T>(V, N, Q, S, W, U2, NU2);
    EXPECT_EQ(U, U2);  // the matrix form is the dual quaternion form
    EXPECT_EQ(NU, NU2);
    Q.row(trial % 6) *= -1;
    if (trial > 4) Q.row((trial + 1) % 6) *= -1;
    dqs<T>(V, N, Q, S, W, U2, NU2);
    EXPECT_LE((U - U2).template cast<double>().cwiseAbs().maxCoeff(), this->tol() * 10) << trial;
    EXPECT_LE((NU - NU2).template cast<double>().cwiseAbs().maxCoeff(), this->tol() * 10) << trial;
  }
}

TYPED_TEST(Dqs, RigidPosesKeepDistancesToASingleInfluenceBone) {
  using T = TypeParam;
  expect_single_bone_distances_kept<T>(
      [](const Rows3<T>& V, const SkinTransforms& M, const SkinInfluences& W, Rows3<T>& U) { dqs<T>(V, M, W, U); }, 26,
      this->tol() * 10);
}

TYPED_TEST(Dqs, NormalsAreUnitAndRotatedForASingleBone) {
  using T = TypeParam;
  std::mt19937 gen(27);
  for (int trial = 0; trial < 10; ++trial) {
    // Rigid: R n; non-rigid: R S^-T n = A^-T n up to length.
    const Mat4 m = trial % 2 ? random_rigid(gen) : random_affine(gen);
    std::vector<std::vector<std::pair<int, float>>> rows(200, {{1, 1.0f}});
    const SkinInfluences W = from_rows(rows).build(2);
    const Rows3<T> V = random_points<T>(gen, 200), N = random_normals<T>(gen, 200);
    Rows3<T> U(200, 3), NU(200, 3);
    dqs<T>(V, N, to_rows({random_rigid(gen), m}), W, U, NU);
    const Eigen::Matrix3d inv_t = m.topLeftCorner<3, 3>().inverse().transpose();
    for (Eigen::Index v = 0; v < 200; ++v) {
      const Eigen::Vector3d want = (inv_t * row3<T>(N, v)).normalized();
      EXPECT_NEAR(NU.row(v).template cast<double>().norm(), 1, this->tol());
      EXPECT_LE((row3<T>(NU, v) - want).norm(), this->tol() * 20) << trial;
    }
  }
}

TYPED_TEST(Dqs, RejectsBadInput) {
  using T = TypeParam;
  std::mt19937 gen(28);
  const SkinTransforms M = to_rows({random_rigid(gen), random_rigid(gen)});
  DualQuatRows Q(2, 8);
  StretchRows S(2, 9);
  marionette::skin_dual_quaternions(M, Q, S);
  const SkinInfluences W = random_influences(gen, 10, 2, 2).build(2);
  Rows3<T> V = random_points<T>(gen, 10), N = random_normals<T>(gen, 10), U(10, 3), NU(10, 3);
  EXPECT_NO_THROW(dqs<T>(V, N, Q, S, W, U, NU));
  EXPECT_NO_THROW(dqs<T>(V, N, Q, S.topRows(0), W, U, NU));  // no stretch: all rigid
  EXPECT_THROW(dqs<T>(V, N, Q.topRows(1), S.topRows(1), W, U, NU), invalid_input);  // #B differs
  EXPECT_THROW(dqs<T>(V, N, Q, S.topRows(1), W, U, NU), invalid_input);              // S rows
  DualQuatRows bad = Q;
  bad.row(1).head<4>() *= 1.01;  // real part not unit
  EXPECT_THROW(dqs<T>(V, N, bad, S, W, U, NU), invalid_input);
  bad = Q;
  bad.row(0).tail<4>() += 0.1 * bad.row(0).head<4>();  // dual part not orthogonal
  EXPECT_THROW(dqs<T>(V, N, bad, S, W, U, NU), invalid_input);
  bad = Q;
  bad(0, 6) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(dqs<T>(V, N, bad, S, W, U, NU), invalid_input);
  StretchRows badS = S;
  badS(1, 4) = std::numeric_limits<double>::infinity();
  EXPECT_THROW(dqs<T>(V, N, Q, badS, W, U, NU), invalid_input);
  SkinTransforms badM = M;
  badM(0, 2) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(dqs<T>(V, badM, W, U), invalid_input);
  Rows3<T> badV = V;
  badV(3, 0) = std::numeric_limits<T>::quiet_NaN();
  EXPECT_THROW(dqs<T>(badV, M, W, U), invalid_input);
  EXPECT_THROW(dqs<T>(V, M, W, U.topRows(3)), invalid_input);
}

}  // namespace
