// Sparse deltas against the dense differences they stand for: exact round trip
// at threshold 0, the threshold rule counted by brute force, baked weights,
// density, CSR order; bad input.
#include "marionette/blendshape/sparse_deltas.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "blendshape_testing.h"
#include "marionette/error.h"

namespace {

using marionette::invalid_input;
using marionette::SparseDeltas;
using namespace blendshape_testing;

template <typename T>
class SparseDeltasTest : public ::testing::Test {};
TYPED_TEST_SUITE(SparseDeltasTest, Scalars);

TYPED_TEST(SparseDeltasTest, ThresholdZeroRoundTripsExactly) {
  using T = TypeParam;
  std::mt19937 gen(1);
  const Rows3<T> base = random_rows<T>(gen, 700);
  SparseDeltas<T> D(700);
  std::vector<Rows3<T>> targets;
  for (double fraction : {0.0, 0.05, 0.3, 1.0}) {
    targets.push_back(moved_rows<T>(gen, base, fraction));
    D.add(base, targets.back(), T(0));
  }
  ASSERT_EQ(D.count(), 4);
  Eigen::Index moved_total = 0;
  for (int i = 0; i < 4; ++i) {
    const Rows3<T> want = targets[i] - base;  // the same float subtraction
    EXPECT_EQ(D.dense(i), want) << i;
    for (Eigen::Index v = 0; v < 700; ++v) moved_total += want.row(v).cwiseAbs().maxCoeff() > 0;
  }
  EXPECT_EQ(D.nonzeros(), moved_total);
  EXPECT_DOUBLE_EQ(D.density(), double(moved_total) / (4 * 700));
  EXPECT_EQ(D.dense(0), Rows3<T>::Zero(700, 3));
}

TYPED_TEST(SparseDeltasTest, ThresholdDropsSmallRowsOnly) {
  using T = TypeParam;
  std::mt19937 gen(2);
  const Rows3<T> deltas = random_rows<T>(gen, 1000, 1.0);
  for (T threshold : {T(0.1), T(0.5), T(0.9), T(2)}) {
    SparseDeltas<T> D(1000);
    D.add_deltas(deltas, threshold);
    const Rows3<T> kept = D.dense(0);
    Eigen::Index expected = 0;
    for (Eigen::Index v = 0; v < 1000; ++v) {
      const bool big = deltas.row(v).cwiseAbs().maxCoeff() > threshold;
      expected += big;
      if (big) EXPECT_EQ(kept.row(v), deltas.row(v)) << v;
      else EXPECT_EQ(kept.row(v).cwiseAbs().maxCoeff(), T(0)) << v;
    }
    EXPECT_EQ(D.nonzeros(), expected) << threshold;
  }
}

TYPED_TEST(SparseDeltasTest, IndicesAscendPerTarget) {
  using T = TypeParam;
  std::mt19937 gen(3);
  const Rows3<T> base = random_rows<T>(gen, 300);
  SparseDeltas<T> D(300);
  for (int i = 0; i < 5; ++i) D.add(base, moved_rows<T>(gen, base, 0.2), T(0));
  ASSERT_EQ(D.offsets().size(), 6u);
  EXPECT_EQ(D.offsets().front(), 0);
  EXPECT_EQ(D.offsets().back(), D.nonzeros());
  for (int i = 0; i < 5; ++i)
    for (Eigen::Index e = D.offsets()[i] + 1; e < D.offsets()[i + 1]; ++e)
      EXPECT_LT(D.indices()[e - 1], D.indices()[e]);
}

TYPED_TEST(SparseDeltasTest, WeightsAreBakedAndZeroWeightRowsDropped) {
  using T = TypeParam;
  std::mt19937 gen(4);
  const Rows3<T> base = random_rows<T>(gen, 400);
  const Rows3<T> target = moved_rows<T>(gen, base, 1.0);
  Eigen::Matrix<T, Eigen::Dynamic, 1> g(400);
  std::uniform_real_distribution<double> u(0, 1);
  for (Eigen::Index v = 0; v < 400; ++v) g[v] = v % 3 == 0 ? T(0) : static_cast<T>(u(gen));
  SparseDeltas<T> D(400);
  D.add(base, target, T(0), g);
  const Rows3<T> got = D.dense(0);
  for (Eigen::Index v = 0; v < 400; ++v)
    for (int c = 0; c < 3; ++c) EXPECT_EQ(got(v, c), g[v] * (target(v, c) - base(v, c)));
  Eigen::Index nonzero_weights = 0;
  for (Eigen::Index v = 0; v < 400; ++v)
    nonzero_weights += g[v] != 0 && (target.row(v) - base.row(v)).cwiseAbs().maxCoeff() > 0;
  EXPECT_EQ(D.nonzeros(), nonzero_weights);
}

TYPED_TEST(SparseDeltasTest, EmptyMeshAndNoTargets) {
  using T = TypeParam;
  SparseDeltas<T> none(0);
  EXPECT_EQ(none.count(), 0);
  EXPECT_EQ(none.density(), 0.0);
  none.add_deltas(Rows3<T>(0, 3), T(0));
  EXPECT_EQ(none.count(), 1);
  EXPECT_EQ(none.nonzeros(), 0);
}

TYPED_TEST(SparseDeltasTest, BadInputThrows) {
  using T = TypeParam;
  std::mt19937 gen(5);
  const Rows3<T> base = random_rows<T>(gen, 10);
  SparseDeltas<T> D(10);
  EXPECT_THROW(D.add(base, random_rows<T>(gen, 9), T(0)), invalid_input);
  EXPECT_THROW(D.add(base, base, T(-1)), invalid_input);
  EXPECT_THROW(D.add(base, base, std::numeric_limits<T>::quiet_NaN()), invalid_input);
  EXPECT_THROW(D.add(base, base, T(0), Eigen::Matrix<T, Eigen::Dynamic, 1>::Ones(3)), invalid_input);
  Rows3<T> bad = base;
  bad(4, 1) = std::numeric_limits<T>::infinity();
  EXPECT_THROW(D.add(base, bad, T(0)), invalid_input);
  EXPECT_THROW(D.add_deltas(bad, T(0)), invalid_input);
  EXPECT_EQ(D.count(), 0);  // nothing half-added
  EXPECT_THROW(D.dense(0), invalid_input);
  EXPECT_THROW(SparseDeltas<T>(-1), invalid_input);
}

}  // namespace
