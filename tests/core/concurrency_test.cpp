// The core is called from many threads at once (batch requests, server workers): results must
// equal the sequential ones and nothing may crash (GLPK environments are per thread).
#include <gtest/gtest.h>

#include <random>
#include <thread>

#include "qp/core/explore/explore.h"
#include "qp/core/fill/fill_patch.h"
#include "solve_patch.h"

namespace {

TEST(Concurrency, parallel_quadrangulations_equal_sequential_ones) {
  std::mt19937 rng(7);
  std::vector<std::vector<int>> inputs;
  while (inputs.size() < 300) {
    std::uniform_int_distribution<int> n_dist(2, 6), side(1, 12);
    std::vector<int> l(n_dist(rng));
    int total = 0;
    for (int& x : l) total += (x = side(rng));
    if (total % 2 == 0 && total >= 4) inputs.push_back(l);
  }
  std::vector<qp::PatternChoice> expected;
  std::vector<size_t> expected_faces;
  for (const auto& l : inputs) {
    auto q = qp::testing::solve_patch(l);
    ASSERT_TRUE(q.ok());
    expected.push_back(q->choice);
    expected_faces.push_back(q->mesh.faces.size());
  }
  const int threads = 8;
  std::vector<int> mismatches(threads, 0);
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t) {
    pool.emplace_back([&, t] {
      for (int round = 0; round < 2; ++round) {
        for (size_t i = t; i < inputs.size(); i += threads / 2) {
          auto q = qp::testing::solve_patch(inputs[i]);
          if (!q.ok() || !(q->choice == expected[i]) || q->mesh.faces.size() != expected_faces[i])
            ++mismatches[t];
          if (i % 7 == 0) {
            auto alts = qp::list_alternatives(inputs[i]);
            if (alts.empty()) ++mismatches[t];
          }
        }
      }
    });
  }
  for (auto& th : pool) th.join();
  for (int t = 0; t < threads; ++t) EXPECT_EQ(mismatches[t], 0) << "thread " << t;
}

}  // namespace
