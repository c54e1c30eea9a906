#include "marionette/mocap/bvh_write.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <sstream>

#include "marionette/error.h"
#include "marionette/mocap/bvh_read.h"
#include "marionette/mocap/take_world_positions.h"
#include "take_testing.h"

using namespace marionette;
using namespace marionette::take_testing;
using c = channel;

namespace {

take round_trip(const take& t, const bvh_write_options& o = {}) {
  std::stringstream s;
  bvh_write(s, t, o);
  return bvh_read(s, "written.bvh");
}

take::Rows3d positions(const take& t) {
  take::Rows3d P(t.motion.rows() * Eigen::Index(t.names.size()), 3);
  take_world_positions(t, P);
  return P;
}

// A take whose joints are already in depth-first order (as a file lists them).
take dfs_take(std::mt19937& gen, int frames) {
  take t = random_take(gen, 9, frames);
  t.parents = {-1, 0, 1, 1, 0, -1, 5, 6, 5};
  t.motion.col(t.channel_start[5]) *= 1;  // j5 is a root already when random_take made it one; keep channels
  take u = make_take(t.parents, t.channels, frames);
  u.offsets = t.offsets;
  u.motion = t.motion;
  u.end_sites.row(2) << 0.5, -0.25, 1e-3;
  u.end_sites.row(8) << 0, 1, 0;
  u.frame_time = 0.008333;
  return u;
}

}  // namespace

TEST(mocap_bvh_write, keeping_the_orders_round_trips_exactly) {
  std::mt19937 gen(7);
  const take t = dfs_take(gen, 40);
  const take r = round_trip(t);
  EXPECT_EQ(r.names, t.names);
  EXPECT_EQ(r.parents, t.parents);
  EXPECT_EQ(r.channels[1], t.channels[1]);
  EXPECT_EQ(r.offsets, t.offsets);
  EXPECT_EQ(r.frame_time, t.frame_time);
  EXPECT_TRUE(r.end_sites.row(2) == t.end_sites.row(2));
  EXPECT_TRUE(r.end_sites.row(0).array().isNaN().all());
  // Roots gain position channels where the take had none; the rest is copied bit for bit.
  ASSERT_EQ(r.motion.rows(), t.motion.rows());
  for (int j = 0; j < 9; ++j) {
    const int extra = (t.parents[j] < 0 && t.channels[j].size() == 3) ? 3 : 0;
    ASSERT_EQ(r.channels[j].size(), t.channels[j].size() + extra) << j;
    EXPECT_EQ(r.motion.middleCols(r.channel_start[j] + extra, t.channels[j].size()),
              t.motion.middleCols(t.channel_start[j], t.channels[j].size()))
        << j;
  }
  EXPECT_LT((positions(r) - positions(t)).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(mocap_bvh_write, another_rotation_order_keeps_the_world_motion) {
  std::mt19937 gen(8);
  for (const char* order : {"XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX"}) {
    const take t = dfs_take(gen, 60);
    const take r = round_trip(t, {{order}, false});
    for (int j = 0; j < 9; ++j) {
      const auto& ch = r.channels[j];
      ASSERT_GE(ch.size(), 3u);
      for (int k = 0; k < 3; ++k) EXPECT_EQ(int(ch[ch.size() - 3 + k]) - 3, order[k] - 'X');
    }
    EXPECT_LT((positions(r) - positions(t)).cwiseAbs().maxCoeff(), 1e-9) << order;
  }
}

TEST(mocap_bvh_write, per_joint_orders_axes_and_all_positions) {
  std::mt19937 gen(9);
  const take t = random_take(gen, 6, 30, true);  // random ASF-like axes: rotations are re-expressed
  bvh_write_options o;
  o.rotation_orders = {"ZYX", "", "XZY", "YXZ", "", "ZXY"};
  o.positions_all = true;
  const take r = round_trip(t, o);
  for (int j = 0; j < 6; ++j) {
    EXPECT_EQ(r.channels[j].size(), 6u);
    EXPECT_TRUE(r.axes.row(j) == Eigen::RowVector4d(1, 0, 0, 0));
  }
  // The file lists joints depth first: compare by name.
  const auto P = positions(t), Q = positions(r);
  for (int j = 0; j < 6; ++j) {
    const int k = int(std::find(r.names.begin(), r.names.end(), t.names[j]) - r.names.begin());
    for (int f = 0; f < 30; ++f) EXPECT_LT((at(P, 6, f, j) - at(Q, 6, f, k)).norm(), 1e-9);
  }
}

TEST(mocap_bvh_write, converted_angles_are_unwrapped_frame_to_frame) {
  // Two turns about Z written in another order: no 360 jumps, no branch flips.
  take t = make_take({-1}, {{c::z_rotation, c::x_rotation, c::y_rotation}}, 241);
  for (int f = 0; f < 241; ++f) t.motion.row(f) << 3.0 * f, 10 * std::sin(0.1 * f), 15;
  const take r = round_trip(t, {{"XYZ"}, false});
  for (int f = 1; f < 241; ++f)
    for (int k = 3; k < 6; ++k) EXPECT_LT(std::abs(r.motion(f, k) - r.motion(f - 1, k)), 10) << f << " " << k;
  EXPECT_LT((positions(r) - positions(t)).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_GT(std::abs(r.motion(240, 5) - r.motion(0, 5)), 600);  // the turns are kept, not wrapped
}

TEST(mocap_bvh_write, bad_options_and_takes_throw_before_writing) {
  const take t = make_take({-1}, {{c::z_rotation}});
  std::stringstream s;
  EXPECT_THROW(bvh_write(s, t, {{"XXY"}, false}), invalid_input);
  EXPECT_THROW(bvh_write(s, t, {{"XYZ", "XYZ"}, false}), invalid_input);
  take bad = t;
  bad.motion.resize(1, 2);
  EXPECT_THROW(bvh_write(s, bad, {}), invalid_input);
  bad = t;
  bad.names = {"a b\nc"};
  EXPECT_THROW(bvh_write(s, bad, {}), invalid_input);
  bad = t;
  bad.names = {"a {b}"};  // would not read back as itself
  EXPECT_THROW(bvh_write(s, bad, {}), invalid_input);
  bad.names = {" a"};
  EXPECT_THROW(bvh_write(s, bad, {}), invalid_input);
  EXPECT_TRUE(s.str().empty());
  const std::string path = "/tmp/marionette_bvh_write_test_never.bvh";
  std::remove(path.c_str());
  EXPECT_THROW(bvh_write(path, t, {{"XQZ"}, false}), invalid_input);
  EXPECT_EQ(std::fopen(path.c_str(), "r"), nullptr);
}

// Mutated files (bytes flipped, cut, spliced, keywords and odd numbers inserted): the
// reader either refuses one with invalid_input naming its line, or accepts it, and then
// the take written in another order reads back to the same world positions.
TEST(mocap_bvh_write, mutated_files_are_refused_cleanly_or_round_trip) {
  std::mt19937 gen(11);
  std::stringstream seed_text;
  bvh_write(seed_text, dfs_take(gen, 4));
  const std::string seed = seed_text.str();
  const char* const inserts[] = {"{", "}", "JOINT y", "End Site", "OFFSET", "CHANNELS 3", "CHANNELS 9", "MOTION",
                                 "Frames:", "nan", "1e400", "-", "+", "\n", "\r\n", " ", "0", "Zrotation",
                                 "999999999999"};
  int accepted = 0;
  for (int n = 0; n < 3000; ++n) {
    std::string s = seed;
    for (int k = 0, m = 1 + int(gen() % 3); k < m && !s.empty(); ++k) {
      const std::size_t at = gen() % s.size();
      switch (gen() % 4) {
        case 0: s[at] = char(gen() % 256); break;
        case 1: s.erase(at, 1 + gen() % 8); break;
        case 2: s.insert(at, inserts[gen() % (sizeof inserts / sizeof *inserts)]); break;
        default: s.insert(at, s.substr(gen() % s.size(), gen() % 20)); break;
      }
    }
    std::istringstream in(s);
    take t;
    try {
      t = bvh_read(in, "m.bvh");
    } catch (const invalid_input& e) {
      EXPECT_EQ(std::string(e.what()).substr(0, 6), "m.bvh:") << e.what();
      continue;
    }
    ++accepted;
    const take r = round_trip(t, {{"YZX"}, false});
    const auto P = positions(t);
    const double scale = std::max(1.0, P.cwiseAbs().maxCoeff());
    EXPECT_LE((positions(r) - P).cwiseAbs().maxCoeff(), 1e-9 * scale) << n;
  }
  EXPECT_GT(accepted, 100);  // the mutations leave many files valid (numbers changed, spaces added)
}
