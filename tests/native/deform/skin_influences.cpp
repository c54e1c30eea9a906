// The influence table: normalisation, ordering, dropped zeros and validation,
// checked entry by entry against the raw arrays it was built from.
#include "marionette/deform/skin_influences.h"

#include <gtest/gtest.h>

#include <limits>
#include <map>

#include "marionette/error.h"
#include "skin_testing.h"

namespace {

using marionette::invalid_input;
using namespace skin_testing;

TEST(SkinInfluences, NormalisesSortsAndKeepsTheBoneWeightPairs) {
  std::mt19937 gen(1);
  for (int trial = 0; trial < 20; ++trial) {
    const int bones = 1 + trial * 3;
    const RawInfluences raw = random_influences(gen, 300, bones, 9);
    const SkinInfluences W = raw.build(bones);
    ASSERT_EQ(W.vertex_count(), 300);
    ASSERT_EQ(W.bone_count(), bones);
    int most = 0;
    for (Eigen::Index v = 0; v < 300; ++v) {
      // Input: bone -> weight (random_influences uses distinct bones per vertex).
      std::map<int, double> want;
      double total = 0;
      for (int i = raw.offsets[v]; i < raw.offsets[v + 1]; ++i) {
        want[raw.bones[i]] = raw.weights[i];
        total += raw.weights[i];
      }
      const int begin = W.offsets()[v], end = W.offsets()[v + 1];
      ASSERT_EQ(end - begin, int(want.size()));
      most = std::max(most, end - begin);
      double sum = 0;
      for (int i = begin; i < end; ++i) {
        ASSERT_TRUE(want.count(W.bones()[i]));
        EXPECT_NEAR(W.weights()[i], want[W.bones()[i]] / total, 1e-7);
        if (i > begin) EXPECT_GE(W.weights()[i - 1], W.weights()[i]);
        sum += W.weights()[i];
      }
      EXPECT_NEAR(sum, 1.0, 1e-6);
    }
    EXPECT_EQ(W.max_influences(), most);
  }
}

TEST(SkinInfluences, WithoutNormalisationTheWeightsAreKept) {
  const RawInfluences raw = from_rows({{{0, 0.25f}, {2, 0.5f}}, {{1, 3.0f}}});
  const SkinInfluences W = raw.build(3, false);
  EXPECT_EQ(W.bones()[0], 2);
  EXPECT_EQ(W.weights()[0], 0.5f);
  EXPECT_EQ(W.weights()[1], 0.25f);
  EXPECT_EQ(W.weights()[2], 3.0f);
}

TEST(SkinInfluences, ZeroWeightsAreDroppedAndAllZeroVerticesStayAtRest) {
  const RawInfluences raw = from_rows({{{0, 0.0f}, {1, 2.0f}}, {{0, 0.0f}, {1, 0.0f}}, {}, {{2, 1.0f}}});
  const SkinInfluences W = raw.build(3);
  ASSERT_EQ(W.vertex_count(), 4);
  EXPECT_EQ(W.offsets(), (Eigen::VectorXi(5) << 0, 1, 1, 1, 2).finished());
  EXPECT_EQ(W.bones(), Eigen::Vector2i(1, 2));
  EXPECT_EQ(W.weights(), Eigen::Vector2f(1, 1));
  EXPECT_EQ(W.max_influences(), 1);
}

TEST(SkinInfluences, TiesKeepTheirInputOrder) {
  const SkinInfluences W = from_rows({{{3, 0.2f}, {1, 0.4f}, {0, 0.4f}, {2, 0.2f}}}).build(4);
  EXPECT_EQ(W.bones(), Eigen::Vector4i(1, 0, 3, 2));
}

TEST(SkinInfluences, EmptyTables) {
  const SkinInfluences none;
  EXPECT_EQ(none.vertex_count(), 0);
  const SkinInfluences W = from_rows({}).build(0);
  EXPECT_EQ(W.vertex_count(), 0);
  EXPECT_EQ(W.influence_count(), 0);
  const SkinInfluences bare = from_rows({{}, {}}).build(0);
  EXPECT_EQ(bare.vertex_count(), 2);
}

TEST(SkinInfluences, RejectsBadInput) {
  const RawInfluences good = from_rows({{{0, 0.5f}, {1, 0.5f}}, {{1, 1.0f}}});
  EXPECT_NO_THROW(good.build(2));
  auto with = [&](auto change) {
    RawInfluences r = good;
    change(r);
    return r;
  };
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  EXPECT_THROW(good.build(1), invalid_input);   // bone 1 out of range
  EXPECT_THROW(good.build(-1), invalid_input);  // negative bone count
  EXPECT_THROW(with([](auto& r) { r.bones[0] = -1; }).build(2), invalid_input);
  EXPECT_THROW(with([&](auto& r) { r.weights[1] = -0.1f; }).build(2), invalid_input);
  EXPECT_THROW(with([&](auto& r) { r.weights[1] = nan; }).build(2), invalid_input);
  EXPECT_THROW(with([&](auto& r) { r.weights[2] = inf; }).build(2), invalid_input);
  EXPECT_THROW(with([](auto& r) { r.offsets[0] = 1; }).build(2), invalid_input);
  EXPECT_THROW(with([](auto& r) { r.offsets[1] = 4; }).build(2), invalid_input);  // decreasing
  EXPECT_THROW(with([](auto& r) { r.offsets[2] = 2; }).build(2), invalid_input);  // does not end at #I
  EXPECT_THROW(with([](auto& r) { r.weights.conservativeResize(2); }).build(2), invalid_input);
  EXPECT_THROW(with([](auto& r) { r.offsets.resize(0); }).build(2), invalid_input);
}

}  // namespace
