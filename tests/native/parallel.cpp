// parallel.h: every index is visited exactly once, below and above the
// parallel threshold; empty and negative ranges call nothing; below the
// threshold the body runs once over the whole range; parallel_first_failure
// returns the smallest failing index (checked against a serial scan), also
// when a later failure is found first in time.
#include "marionette/parallel.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstddef>
#include <mutex>
#include <random>
#include <thread>
#include <utility>
#include <vector>

namespace {

using marionette::parallel_chunks;
using marionette::parallel_first_failure;
using marionette::parallel_for;

constexpr std::ptrdiff_t kThreshold = 1000;

TEST(parallel, chunks_cover_the_range_once_below_and_above_the_threshold) {
  for (std::ptrdiff_t n : {1, 7, 999, 1000, 1001, 50000}) {
    std::vector<std::atomic<int>> seen(static_cast<size_t>(n));
    std::mutex m;
    std::vector<std::pair<std::ptrdiff_t, std::ptrdiff_t>> chunks;
    parallel_chunks(n, kThreshold, [&](std::ptrdiff_t a, std::ptrdiff_t b) {
      {
        std::lock_guard<std::mutex> lock(m);
        chunks.emplace_back(a, b);
      }
      for (std::ptrdiff_t i = a; i < b; ++i) seen[size_t(i)]++;
    }, 64);
    for (std::ptrdiff_t i = 0; i < n; ++i) ASSERT_EQ(seen[size_t(i)].load(), 1) << "n " << n << " index " << i;
    for (const auto& c : chunks) EXPECT_LT(c.first, c.second) << "n " << n;  // no empty chunk
    if (n < kThreshold) {
      ASSERT_EQ(chunks.size(), 1u) << "below the threshold the body runs once";
      EXPECT_EQ(chunks[0], std::make_pair(std::ptrdiff_t(0), n));
    } else {
      EXPECT_GT(chunks.size(), 1u) << "n " << n << " is split into chunks of the grain";
    }
  }
}

TEST(parallel, empty_and_negative_ranges_call_nothing) {
  int calls = 0;
  for (std::ptrdiff_t n : {0, -1, -5000}) {
    parallel_chunks(n, 0, [&](std::ptrdiff_t, std::ptrdiff_t) { ++calls; });
    parallel_for(n, 0, [&](std::ptrdiff_t) { ++calls; });
    EXPECT_EQ(parallel_first_failure(n, 0, [&](std::ptrdiff_t) { ++calls; return false; }), -1);
  }
  EXPECT_EQ(calls, 0);
}

TEST(parallel, for_visits_each_index_once) {
  for (std::ptrdiff_t n : {3, 20000}) {
    std::vector<std::atomic<int>> seen(static_cast<size_t>(n));
    parallel_for(n, kThreshold, [&](std::ptrdiff_t i) { seen[size_t(i)]++; }, 16);
    for (std::ptrdiff_t i = 0; i < n; ++i) ASSERT_EQ(seen[size_t(i)].load(), 1) << "n " << n << " index " << i;
  }
}

TEST(parallel, first_failure_is_the_smallest_failing_index) {
  std::mt19937 gen(7);
  for (std::ptrdiff_t n : {1, 10, 999, 1000, 4096, 100000}) {
    for (int trial = 0; trial < 20; ++trial) {
      // A few failures at random places (or none), some in the same chunk.
      std::vector<char> bad(size_t(n), 0);
      const int count = trial % 5;
      for (int k = 0; k < count; ++k) bad[std::uniform_int_distribution<std::ptrdiff_t>(0, n - 1)(gen)] = 1;
      std::ptrdiff_t want = -1;
      for (std::ptrdiff_t i = 0; i < n; ++i)
        if (bad[size_t(i)]) {
          want = i;
          break;
        }
      const auto got = parallel_first_failure(n, kThreshold, [&](std::ptrdiff_t i) { return !bad[size_t(i)]; }, 128);
      ASSERT_EQ(got, want) << "n " << n << " trial " << trial;
    }
  }
  EXPECT_EQ(parallel_first_failure(5, kThreshold, [](std::ptrdiff_t) { return true; }), -1);
  EXPECT_EQ(parallel_first_failure(5, kThreshold, [](std::ptrdiff_t) { return false; }), 0);
}

TEST(parallel, first_failure_does_not_depend_on_which_thread_finds_one_first) {
  // Items of the first half are slow, so the failure near the end is found first
  // in time when two threads run (and last when one does): the answer is the
  // earlier index either way.
  const std::ptrdiff_t n = 20000, early = 10, late = n - 10;
  const auto got = parallel_first_failure(n, kThreshold, [&](std::ptrdiff_t i) {
    if (i < n / 2 && i % 512 == 0) std::this_thread::sleep_for(std::chrono::milliseconds(2));
    return i != early && i != late;
  }, 512);
  EXPECT_EQ(got, early);
}

}  // namespace
