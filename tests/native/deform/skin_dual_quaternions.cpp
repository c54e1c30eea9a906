// skin_dual_quaternions: the dual quaternion reproduces the rigid part (read
// back with Eigen::Quaternion), R S = A with R a rotation and S symmetric, the
// same S as an eigen-decomposition polar, exact identity stretch for rigid bones.
#include "marionette/deform/skin_dual_quaternions.h"

#include <gtest/gtest.h>

#include <limits>

#include "marionette/error.h"
#include "skin_testing.h"

namespace {

using marionette::DualQuatRows;
using marionette::invalid_input;
using marionette::skin_dual_quaternions;
using marionette::StretchRows;
using namespace skin_testing;

using RowMat3 = Eigen::Matrix<double, 3, 3, Eigen::RowMajor>;

struct Split {
  DualQuatRows Q;
  StretchRows S;
};

Split split(const std::vector<Mat4>& mats) {
  Split s{DualQuatRows(mats.size(), 8), StretchRows(mats.size(), 9)};
  skin_dual_quaternions(to_rows(mats), s.Q, s.S);
  return s;
}

Eigen::Quaterniond real_part(const DualQuatRows& Q, Eigen::Index b) {
  return Eigen::Quaterniond(Q(b, 0), Q(b, 1), Q(b, 2), Q(b, 3));
}

// The rigid map of dual quaternion b: R(q0), t = 2 (qe q0*).vec().
Mat4 rigid_of(const DualQuatRows& Q, Eigen::Index b) {
  const Eigen::Quaterniond q0 = real_part(Q, b), qe(Q(b, 4), Q(b, 5), Q(b, 6), Q(b, 7));
  return rigid(q0, 2 * (qe * q0.conjugate()).vec());
}

TEST(SkinDualQuaternions, RigidBonesAreTheirDualQuaternionAndNoStretch) {
  std::mt19937 gen(5);
  std::vector<Mat4> mats;
  for (int b = 0; b < 200; ++b) mats.push_back(random_rigid(gen, 10));
  // Rotations by about pi (w ~ 0) and the identity: the quaternion branches.
  mats.push_back(rigid(Eigen::Quaterniond(Eigen::AngleAxisd(std::acos(-1.0), Eigen::Vector3d(1, 2, 3).normalized())),
                       Eigen::Vector3d(1, 0, 0)));
  mats.push_back(Mat4::Identity());
  const Split s = split(mats);
  const Eigen::Matrix<double, 1, 9> identity = (Eigen::Matrix<double, 1, 9>() << 1, 0, 0, 0, 1, 0, 0, 0, 1).finished();
  for (size_t b = 0; b < mats.size(); ++b) {
    EXPECT_NEAR(s.Q.row(b).head<4>().norm(), 1, 1e-14);
    EXPECT_GE(s.Q(b, 0), 0);
    EXPECT_NEAR(s.Q.row(b).head<4>().dot(s.Q.row(b).tail<4>()), 0, 1e-13);
    EXPECT_LE((rigid_of(s.Q, b) - mats[b]).cwiseAbs().maxCoeff(), 1e-12) << b;
    EXPECT_EQ(s.S.row(b), identity) << b;
  }
}

TEST(SkinDualQuaternions, NonRigidBonesSplitIntoRotationAndSymmetricStretch) {
  std::mt19937 gen(6);
  std::vector<Mat4> mats;
  for (int b = 0; b < 300; ++b) {
    Mat4 m = random_affine(gen, b % 7 == 0 ? std::pow(10.0, -uniform(gen, 3, 12)) : 0);
    if (b % 5 == 0) m.col(1) = -m.col(1);  // a reflection
    mats.push_back(m);
  }
  mats.push_back(rigid(Eigen::Quaterniond::Identity(), Eigen::Vector3d(1, 2, 3)));
  mats.back().topLeftCorner<3, 3>() *= 0;  // scaled to nothing
  const Split s = split(mats);
  for (size_t b = 0; b < mats.size(); ++b) {
    const Eigen::Matrix3d A = mats[b].topLeftCorner<3, 3>();
    const Eigen::Matrix3d S = Eigen::Map<const RowMat3>(s.S.row(b).data());
    const Mat4 Rt = rigid_of(s.Q, b);
    const Eigen::Matrix3d R = Rt.topLeftCorner<3, 3>();
    EXPECT_NEAR(R.determinant(), 1, 1e-12);
    EXPECT_LE((S - S.transpose()).cwiseAbs().maxCoeff(), 1e-12 * (1 + A.norm()));
    EXPECT_LE((R * S - A).cwiseAbs().maxCoeff(), 1e-12 * (1 + A.norm())) << b;
    EXPECT_LE((Rt.topRightCorner<3, 1>() - mats[b].topRightCorner<3, 1>()).norm(), 1e-12 * 10);
    if (A.determinant() > 1e-6) {  // the positive definite polar is unique: compare
      Eigen::Matrix3d R_ref, S_ref;
      reference_polar(A, R_ref, S_ref);
      EXPECT_LE((S - S_ref).cwiseAbs().maxCoeff(), 1e-9 * S_ref.norm()) << b;
      EXPECT_LE((R - R_ref).cwiseAbs().maxCoeff(), 1e-9) << b;
    }
  }
}

TEST(SkinDualQuaternions, RejectsBadInput) {
  const SkinTransforms I = to_rows({Mat4::Identity(), Mat4::Identity()});
  DualQuatRows Q(2, 8), Q1(1, 8);
  StretchRows S(2, 9);
  EXPECT_THROW(skin_dual_quaternions(I, Q1, S), invalid_input);
  SkinTransforms bad = I;
  bad(1, 3) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(skin_dual_quaternions(bad, Q, S), invalid_input);
  bad = I;
  bad(1, 15) = 2;
  EXPECT_THROW(skin_dual_quaternions(bad, Q, S), invalid_input);
}

}  // namespace
