// skin_blend against separate lbs and dqs calls: b = 0 and b = 1 exactly,
// per-vertex mixes in between (positions and renormalised normals); bad b.
#include "marionette/deform/skin_blend.h"

#include <gtest/gtest.h>

#include <limits>

#include "marionette/deform/dqs.h"
#include "marionette/deform/lbs.h"
#include "marionette/error.h"
#include "skin_testing.h"

namespace {

using marionette::invalid_input;
using marionette::skin_blend;
using namespace skin_testing;

template <typename T>
class SkinBlend : public KernelTest<T> {
 protected:
  using Vec = Eigen::Matrix<T, Eigen::Dynamic, 1>;
  void SetUp() override {
    std::mt19937 gen(30);
    std::vector<Mat4> mats;
    for (int b = 0; b < 7; ++b) mats.push_back(b % 3 ? random_rigid(gen) : random_affine(gen));
    M = to_rows(mats);
    W = random_influences(gen, 3000, 7, 6).build(7);
    V = random_points<T>(gen, 3000);
    N = random_normals<T>(gen, 3000);
    L.resize(3000, 3), LN.resize(3000, 3), D.resize(3000, 3), DN.resize(3000, 3);
    marionette::lbs<T>(V, N, M, W, L, LN);
    marionette::dqs<T>(V, N, M, W, D, DN);
    U.resize(3000, 3), NU.resize(3000, 3);
    b = Vec::NullaryExpr(3000, [&] { return T(uniform(gen, 0, 1)); });
  }
  SkinTransforms M;
  SkinInfluences W;
  Rows3<T> V, N, L, LN, D, DN, U, NU;
  Vec b;
};
TYPED_TEST_SUITE(SkinBlend, Scalars);

TYPED_TEST(SkinBlend, ZeroIsLbsAndOneIsDqs) {
  using T = TypeParam;
  using Vec = Eigen::Matrix<T, Eigen::Dynamic, 1>;
  skin_blend<T>(this->V, this->N, this->M, this->W, Vec::Zero(3000), this->U, this->NU);
  EXPECT_EQ(this->U, this->L);
  EXPECT_EQ(this->NU, this->LN);
  skin_blend<T>(this->V, this->N, this->M, this->W, Vec::Ones(3000), this->U, this->NU);
  EXPECT_EQ(this->U, this->D);
  EXPECT_EQ(this->NU, this->DN);
}

TYPED_TEST(SkinBlend, MixesPerVertex) {
  using T = TypeParam;
  skin_blend<T>(this->V, this->N, this->M, this->W, this->b, this->U, this->NU);
  for (Eigen::Index v = 0; v < 3000; ++v) {
    const double t = this->b[v];
    const Eigen::RowVector3d want = (1 - t) * this->L.row(v).template cast<double>() + t * this->D.row(v).template cast<double>();
    const Eigen::RowVector3d n =
        ((1 - t) * this->LN.row(v).template cast<double>() + t * this->DN.row(v).template cast<double>()).normalized();
    ASSERT_LE((this->U.row(v).template cast<double>() - want).norm(), this->tol() * (1 + want.norm())) << v;
    ASSERT_LE((this->NU.row(v).template cast<double>() - n).norm(), this->tol() * 10) << v;
  }
  // Positions only gives the same positions.
  Rows3<T> U2(3000, 3);
  skin_blend<T>(this->V, this->M, this->W, this->b, U2);
  EXPECT_EQ(U2, this->U);
}

TYPED_TEST(SkinBlend, RejectsBadFactors) {
  using T = TypeParam;
  using Vec = Eigen::Matrix<T, Eigen::Dynamic, 1>;
  Vec bad = this->b;
  EXPECT_THROW(skin_blend<T>(this->V, this->M, this->W, bad.head(2999), this->U), invalid_input);
  bad[5] = T(-0.01);
  EXPECT_THROW(skin_blend<T>(this->V, this->M, this->W, bad, this->U), invalid_input);
  bad[5] = T(1.01);
  EXPECT_THROW(skin_blend<T>(this->V, this->M, this->W, bad, this->U), invalid_input);
  bad[5] = std::numeric_limits<T>::quiet_NaN();
  EXPECT_THROW(skin_blend<T>(this->V, this->M, this->W, bad, this->U), invalid_input);
  EXPECT_THROW(skin_blend<T>(this->V, this->M.topRows(6), this->W, this->b, this->U), invalid_input);
}

}  // namespace
