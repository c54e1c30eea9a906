#include "marionette/math/rotation_batch.h"

#include <gtest/gtest.h>

#include <atomic>

#include "rotation_testing.h"

using namespace marionette;

TEST(rotations_rotation_batch, for_each_reports_the_first_invalid_item) {
  const std::ptrdiff_t big = 3 * rotation_parallel_threshold;  // runs in parallel
  for (std::ptrdiff_t count : {std::ptrdiff_t(0), std::ptrdiff_t(10), big}) {
    std::atomic<std::ptrdiff_t> visited{0};
    EXPECT_EQ(for_each_rotation(count, [&](std::ptrdiff_t) { ++visited; return true; }), -1);
    EXPECT_EQ(visited.load(), count) << "every item, once";
  }
  // Several bad items, in different threads' shares: the first is reported.
  const std::ptrdiff_t first = big / 3 + 1, second = 2 * big / 3, last = big - 1;
  EXPECT_EQ(for_each_rotation(big, [&](std::ptrdiff_t n) { return n != first && n != second && n != last; }), first);
  EXPECT_EQ(for_each_rotation(10, [](std::ptrdiff_t n) { return n < 4; }), 4);
}

TEST(rotations_rotation_batch, items_view_rows_in_place) {
  RotationRows<double> rows(2, 9);
  for (int m = 0; m < 18; ++m) rows(m / 9, m % 9) = m;
  const Eigen::Ref<const RotationRows<double>> view(rows);
  const auto M = item<3, 3>(view, 1);
  EXPECT_EQ(M(0, 1), 10);  // row-major
  EXPECT_EQ(M(2, 0), 15);
  EXPECT_EQ(M.data(), rows.data() + 9);
  Eigen::Ref<RotationRows<double>> out(rows);
  item<3>(out, 0) = Vec3<double>(-1, -2, -3);
  EXPECT_EQ(rows(0, 2), -3);
}

TEST(rotations_rotation_batch, map_and_zip_check_then_compute) {
  RotationRows<double> in(3, 3), out(3, 3), one(1, 3);
  in << 1, 2, 3, 4, 5, 6, 7, 8, 9;
  one << 10, 20, 30;
  map_rotations<RotationInput::finite, Shape<3>, Shape<3>, double>("negate", "v", in, out,
                                                            [](const auto& v) { return Vec3<double>(-v); });
  EXPECT_EQ(out(2, 1), -8);
  zip_rotations<RotationInput::finite, Shape<3>, RotationInput::finite, Shape<3>, Shape<3>, double>(
      "add", "a", in, "b", one, out, [](const auto& a, const auto& b) { return Vec3<double>(a + b); });
  EXPECT_EQ(out(1, 0), 14);
  in(1, 1) = std::nan("");
  try {
    map_rotations<RotationInput::finite, Shape<3>, Shape<3>, double>("negate", "v", in, out,
                                                              [](const auto& v) { return Vec3<double>(-v); });
    FAIL();
  } catch (const invalid_input& e) {
    EXPECT_STREQ(e.what(), "v[1] contains NaN or infinite values");
  }
  RotationRows<double> small(2, 3);
  EXPECT_THROW((map_rotations<RotationInput::finite, Shape<3>, Shape<3>, double>(
                   "negate", "v", in, small, [](const auto& v) { return Vec3<double>(-v); })),
               invalid_input);
}
