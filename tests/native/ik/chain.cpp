#include "marionette/ik/chain.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "ik_testing.h"
#include "marionette/error.h"

using namespace marionette;
using namespace marionette::ik_testing;

namespace {

ik::MatrixRows<double> rows_of(const std::vector<Eigen::Affine3d>& M) {
  ik::MatrixRows<double> R(M.size(), 16);
  for (size_t i = 0; i < M.size(); ++i)
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) R(i, 4 * r + c) = M[i].matrix()(r, c);
  return R;
}

std::vector<Eigen::Affine3d> rest_transforms(const Chain& c) {
  std::vector<Eigen::Affine3d> M(c.bones());
  for (Eigen::Index i = 0; i < c.bones(); ++i) {
    M[i].setIdentity();
    M[i].linear() = c.rest_rotation[i];
    M[i].translation() = c.rest_offset[i];
  }
  return M;
}

}  // namespace

TEST(ik_chain, make_chain_reads_rest_matrices) {
  std::mt19937 gen(1);
  const Chain c = random_chain(gen, 7, Joints::free, 1.0, 0.3);
  const Chain d = ik::make_chain<double>(rows_of(rest_transforms(c)), c.length);
  ASSERT_EQ(d.bones(), 7);
  for (int i = 0; i < 7; ++i) {
    EXPECT_LT((d.rest_rotation[i] - c.rest_rotation[i]).norm(), 1e-15);
    EXPECT_LT((d.rest_offset[i] - c.rest_offset[i]).norm(), 1e-15);
  }
  EXPECT_FALSE(d.locked.any());
  EXPECT_FALSE(d.limited.any());
  EXPECT_EQ(d.stiffness.norm(), 0.0);
}

TEST(ik_chain, rest_frames_give_the_same_chain) {
  // The rest head frames in chain space, composed independently, convert back to the chain.
  std::mt19937 gen(2);
  const Chain c = random_chain(gen, 9, Joints::free, 1.0, 0.4);
  std::vector<Eigen::Affine3d> frames(c.bones());
  Eigen::Affine3d M = Eigen::Affine3d::Identity();
  for (Eigen::Index i = 0; i < c.bones(); ++i) {
    M = M * rest_transforms(c)[i];
    frames[i] = M;
    M = M * Eigen::Translation3d(0, c.length(i), 0);
  }
  const Chain d = ik::chain_from_rest_frames<double>(rows_of(frames), c.length);
  for (int i = 0; i < 9; ++i) {
    EXPECT_LT((d.rest_rotation[i] - c.rest_rotation[i]).norm(), 1e-13) << i;
    EXPECT_LT((d.rest_offset[i] - c.rest_offset[i]).norm(), 1e-13) << i;
  }
}

TEST(ik_chain, reach_is_the_straightened_length) {
  // With identity rest rotations and offsets along Y, the rest pose is straight: the
  // root-to-tip distance equals the reach.
  std::mt19937 gen(3);
  Chain c = random_chain(gen, 6, Joints::free, 0.0, 0.0);
  for (int i = 1; i < 6; ++i) c.rest_offset[i] = Eigen::Vector3d(0, uniform(gen, 0, 0.5), 0);
  const auto P = reference_joints(c, Vector::Zero(c.dofs()));
  EXPECT_NEAR(ik::reach(c), (P.row(6) - P.row(0)).norm(), 1e-13);
}

TEST(ik_chain, bad_input_throws) {
  std::mt19937 gen(4);
  const Chain good = random_chain(gen, 3, Joints::mixed);
  EXPECT_NO_THROW(ik::validate_chain(good));
  auto broken = [&](auto&& edit) {
    Chain c = good;
    edit(c);
    return c;
  };
  EXPECT_THROW(ik::validate_chain(broken([](Chain& c) { c.length(1) = 0; })), invalid_input);
  EXPECT_THROW(ik::validate_chain(broken([](Chain& c) { c.length(2) = -1; })), invalid_input);
  EXPECT_THROW(ik::validate_chain(broken([](Chain& c) { c.length(0) = std::nan(""); })), invalid_input);
  EXPECT_THROW(ik::validate_chain(broken([](Chain& c) {
                 c.limited(4) = true;
                 c.min(4) = 0.5;
                 c.max(4) = 0.4;
               })),
               invalid_input);
  EXPECT_THROW(ik::validate_chain(broken([](Chain& c) { c.stiffness(2) = 1.0; })), invalid_input);
  EXPECT_THROW(ik::validate_chain(broken([](Chain& c) { c.stiffness(2) = -0.1; })), invalid_input);
  EXPECT_THROW(ik::validate_chain(broken([](Chain& c) { c.locked.resize(5); })), invalid_input);
  EXPECT_THROW(ik::validate_chain(broken([](Chain& c) { c.rest_offset.pop_back(); })), invalid_input);
  EXPECT_THROW(ik::validate_chain(broken([](Chain& c) { c.rest_rotation[1] *= 2.0; })), invalid_input);
  EXPECT_THROW(ik::validate_chain(broken([](Chain& c) { c.rest_offset[0](1) = INFINITY; })), invalid_input);
  EXPECT_THROW(ik::validate_chain(Chain{}), invalid_input);

  ik::MatrixRows<double> rest = rows_of(rest_transforms(good));
  EXPECT_THROW(ik::make_chain<double>(rest, Vector::Ones(2)), invalid_input);  // sizes
  EXPECT_THROW(ik::make_chain<double>(rest.topRows(0), Vector::Ones(0)), invalid_input);  // empty
  ik::MatrixRows<double> scaled = rest;
  scaled.row(1).head<3>() *= 1.5;  // scale in the 3x3 part
  EXPECT_THROW(ik::make_chain<double>(scaled, good.length), invalid_input);
  ik::MatrixRows<double> projective = rest;
  projective(0, 12) = 0.1;
  EXPECT_THROW(ik::make_chain<double>(projective, good.length), invalid_input);
  ik::MatrixRows<double> nan = rest;
  nan(2, 3) = std::nan("");
  EXPECT_THROW(ik::chain_from_rest_frames<double>(nan, good.length), invalid_input);
}
