// skin_matrices against Eigen's Affine3d composition, the rest pose, aliasing
// and bad input.
#include "marionette/deform/skin_matrices.h"

#include <gtest/gtest.h>

#include <limits>

#include "marionette/error.h"
#include "skin_testing.h"

namespace {

using marionette::invalid_input;
using marionette::skin_matrices;
using namespace skin_testing;

TEST(SkinMatrices, ComposeThePoseWithTheInverseBind) {
  std::mt19937 gen(2);
  std::vector<Mat4> H, B;
  for (int b = 0; b < 40; ++b) {
    H.push_back(random_affine(gen, b % 10 == 0 ? 1e-8 : 0));
    B.push_back(random_rigid(gen));
  }
  std::vector<Mat4> B_inv;
  for (const Mat4& m : B) B_inv.push_back(Eigen::Affine3d(m).inverse(Eigen::Isometry).matrix());
  SkinTransforms M(40, 16);
  skin_matrices(to_rows(H), to_rows(B_inv), M);
  for (int b = 0; b < 40; ++b) {
    const Eigen::Affine3d want = Eigen::Affine3d(H[b]) * Eigen::Affine3d(B[b]).inverse();
    EXPECT_LE((matrix(M, b) - want.matrix()).cwiseAbs().maxCoeff(), 1e-12) << b;
  }
}

TEST(SkinMatrices, TheRestPoseGivesIdentities) {
  std::mt19937 gen(3);
  std::vector<Mat4> B, B_inv;
  for (int b = 0; b < 10; ++b) {
    B.push_back(random_affine(gen));
    B_inv.push_back(B.back().inverse());
  }
  SkinTransforms M(10, 16);
  skin_matrices(to_rows(B), to_rows(B_inv), M);
  for (int b = 0; b < 10; ++b) EXPECT_LE((matrix(M, b) - Mat4::Identity()).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(SkinMatrices, MayWriteOverItsInput) {
  std::mt19937 gen(4);
  const SkinTransforms H = to_rows({random_affine(gen), random_affine(gen)});
  const SkinTransforms B_inv = to_rows({random_rigid(gen), random_rigid(gen)});
  SkinTransforms want(2, 16), M = H;
  skin_matrices(H, B_inv, want);
  skin_matrices(M, B_inv, M);
  EXPECT_EQ(M, want);
}

TEST(SkinMatrices, RejectsBadInput) {
  const SkinTransforms I = to_rows({Mat4::Identity(), Mat4::Identity()});
  SkinTransforms M(2, 16), short_M(1, 16);
  EXPECT_THROW(skin_matrices(I, I, short_M), invalid_input);
  EXPECT_THROW(skin_matrices(I.topRows(1), I, M), invalid_input);
  SkinTransforms bad = I;
  bad(1, 5) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(skin_matrices(bad, I, M), invalid_input);
  EXPECT_THROW(skin_matrices(I, bad, M), invalid_input);
  bad = I;
  bad(0, 13) = 0.5;  // bottom row (0, 0.5, 0, 1): projective
  EXPECT_THROW(skin_matrices(I, bad, M), invalid_input);
  bad(0, 13) = std::numeric_limits<double>::infinity();
  EXPECT_THROW(skin_matrices(bad, I, M), invalid_input);
}

}  // namespace
