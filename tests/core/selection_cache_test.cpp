// The selection cache: LRU order and bounds, the off switch, and agreement with the uncached
// selection when many threads share one small cache (so entries are evicted and refilled
// while others read them).
#include "qp/core/select/selection_cache.h"

#include <gtest/gtest.h>

#include <atomic>
#include <random>
#include <thread>
#include <vector>

#include "qp/core/fill/fill_patch.h"
#include "qp/core/select/select_pattern.h"
#include "solve_patch.h"

namespace {

qp::PatternChoice choice_with_id(int id) { return qp::PatternChoice{id, 0, {1, 2}}; }

TEST(SelectionCache, evicts_the_least_recently_used_entry) {
  qp::SelectionCache cache(2);
  cache.insert({1, 1, 1, 1}, choice_with_id(1));
  cache.insert({2, 2, 2, 2}, choice_with_id(2));
  ASSERT_TRUE(cache.find({1, 1, 1, 1}).has_value());  // {1,1,1,1} is now the most recent
  cache.insert({3, 3, 3, 3}, choice_with_id(3));      // evicts {2,2,2,2}
  EXPECT_FALSE(cache.find({2, 2, 2, 2}).has_value());
  ASSERT_TRUE(cache.find({1, 1, 1, 1}).has_value());
  EXPECT_EQ(cache.find({1, 1, 1, 1})->id, 1);
  EXPECT_EQ(cache.find({3, 3, 3, 3})->id, 3);
  const auto s = cache.stats();
  EXPECT_EQ(s.size, 2u);
  EXPECT_EQ(s.capacity, 2u);
  EXPECT_EQ(s.evictions, 1u);
  EXPECT_EQ(s.hits, 4u);
  EXPECT_EQ(s.misses, 1u);
}

TEST(SelectionCache, insert_refreshes_an_existing_entry) {
  qp::SelectionCache cache(2);
  cache.insert({1, 1, 1, 1}, choice_with_id(1));
  cache.insert({2, 2, 2, 2}, choice_with_id(2));
  cache.insert({1, 1, 1, 1}, choice_with_id(5));  // refresh, no eviction
  cache.insert({3, 3, 3, 3}, choice_with_id(3));  // evicts {2,2,2,2}
  EXPECT_EQ(cache.find({1, 1, 1, 1})->id, 5);
  EXPECT_FALSE(cache.find({2, 2, 2, 2}).has_value());
  EXPECT_EQ(cache.stats().size, 2u);
}

TEST(SelectionCache, capacity_zero_turns_it_off) {
  qp::SelectionCache cache(0);
  cache.insert({8, 6, 4, 10}, choice_with_id(1));
  EXPECT_FALSE(cache.find({8, 6, 4, 10}).has_value());
  auto s = cache.stats();
  EXPECT_EQ(s.size, 0u);
  EXPECT_EQ(s.hits + s.misses, 0u);
  // Selection through a disabled cache still answers, and stores nothing.
  auto with = qp::select_default({8, 6, 4, 10}, &cache);
  auto without = qp::select_default({8, 6, 4, 10});
  ASSERT_TRUE(with.ok());
  EXPECT_EQ(*with, *without);
  EXPECT_EQ(cache.stats().size, 0u);
}

TEST(SelectionCache, shrinking_evicts_and_zero_empties) {
  qp::SelectionCache cache(8);
  for (int i = 1; i <= 8; ++i) cache.insert({i, i, i, i}, choice_with_id(i));
  cache.set_capacity(3);
  EXPECT_EQ(cache.stats().size, 3u);
  EXPECT_TRUE(cache.find({8, 8, 8, 8}).has_value());  // the most recent survive
  EXPECT_FALSE(cache.find({5, 5, 5, 5}).has_value());
  cache.set_capacity(0);
  EXPECT_EQ(cache.stats().size, 0u);
  EXPECT_EQ(cache.stats().evictions, 8u);
}

TEST(SelectionCache, invalid_sides_are_neither_looked_up_nor_stored) {
  qp::SelectionCache cache(4);
  qp::PatchRequest request;
  request.sides = {1, 2, 2};
  request.context.selection_cache = &cache;
  EXPECT_FALSE(qp::solve(request).ok());
  EXPECT_EQ(cache.stats().hits + cache.stats().misses, 0u);
  EXPECT_EQ(cache.stats().size, 0u);
}

TEST(SelectionCache, many_threads_sharing_a_small_cache_get_the_uncached_answers) {
  // 64 distinct valid inputs, N 3..6, a cache of 16: constant eviction under contention.
  std::mt19937 rng(7);
  std::vector<std::vector<int>> inputs;
  while (inputs.size() < 64) {
    std::vector<int> s(3 + rng() % 4);
    int total = 0;
    for (auto& x : s) total += (x = 1 + static_cast<int>(rng() % 12));
    if (total % 2 == 0 && std::find(inputs.begin(), inputs.end(), s) == inputs.end())
      inputs.push_back(s);
  }
  std::vector<qp::PatternChoice> expected;
  for (const auto& s : inputs) expected.push_back(*qp::select_default(s));

  qp::SelectionCache cache(16);
  constexpr int kThreads = 8, kCalls = 600;
  std::atomic<int> mismatches{0};
  std::vector<std::thread> pool;
  for (int t = 0; t < kThreads; ++t) {
    pool.emplace_back([&, t] {
      std::mt19937 local(100 + t);
      qp::PatchRequest opts;
      opts.positions = false;
      opts.context.selection_cache = &cache;
      for (int c = 0; c < kCalls; ++c) {
        // Skewed towards a few inputs so that hits happen as well as evictions.
        const size_t i = (c % 3 == 0) ? local() % inputs.size() : local() % 8;
        auto q = qp::testing::solve_patch(inputs[i], opts);
        if (!q.ok() || q->choice != expected[i]) ++mismatches;
      }
    });
  }
  for (auto& th : pool) th.join();
  EXPECT_EQ(mismatches.load(), 0);
  const auto s = cache.stats();
  EXPECT_EQ(s.hits + s.misses, static_cast<std::uint64_t>(kThreads * kCalls));
  EXPECT_LE(s.size, 16u);
  EXPECT_GT(s.hits, 0u);
  EXPECT_GT(s.evictions, 0u);
}

}  // namespace
