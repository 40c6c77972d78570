// Many threads through the handlers at once must give exactly the serial answers. Each test
// runs in its own process (gtest_discover_tests), so the first one also races the lazy
// catalogue derivation. Run under ThreadSanitizer in CI (tests/sanitize/run.sh tsan).
#include <gtest/gtest.h>

#include <atomic>
#include <functional>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "qp/api/handlers.h"

namespace {

using qp::api::ApiConfig;
using qp::api::Response;

struct Call {
  Response (*handler)(std::string_view, const ApiConfig&);
  std::string body;
};

Response quadrangulate(std::string_view b, const ApiConfig& c) {
  return qp::api::handle_quadrangulate(b, c);
}
Response adjust(std::string_view b, const ApiConfig& c) { return qp::api::handle_adjust(b, c); }
Response transfer(std::string_view b, const ApiConfig& c) { return qp::api::handle_transfer(b, c); }
Response alternatives(std::string_view b, const ApiConfig& c) {
  return qp::api::handle_alternatives(b, c);
}
Response batch(std::string_view b, const ApiConfig& c) { return qp::api::handle_batch(b, c); }

std::vector<Call> mixed_calls() {
  const std::string choice =
      R"("sides":[8,6,4,10],"pattern":{"id":1,"permutation":3,"variables":{"p0":1,"p1":2,"p2":2,"p3":3,"x":3}})";
  return {
      {quadrangulate, R"({"sides":[3,5,2,4]})"},
      {quadrangulate, R"({"sides":[2,4,6],"controls":true,"alternatives":true})"},
      {quadrangulate, R"({"sides":[5,5,5,5,5,5]})"},
      // 3,481 interior vertices: the positions solve runs on two threads of its own.
      {quadrangulate, R"({"sides":[60,60,60,60]})"},
      {quadrangulate, R"({"sides":[4,4,4,4,4]})"},
      {quadrangulate, R"({"sides":[3,5,2,3]})"},
      {quadrangulate, R"({"sides":[3,5,)"},
      {alternatives, R"({"sides":[8,6,4,10]})"},
      {adjust, "{" + choice + R"(,"variable":"p0","direction":"increase"})"},
      {adjust, "{" + choice + R"(,"variable":"x","direction":"increase"})"},
      {transfer, "{" + choice + R"(,"from":"p0","to":"p2"})"},
      {batch, R"({"requests":[{"sides":[3,5,2,4]},{"sides":[1,1]},{"sides":[6,6,6]}]})"},
  };
}

TEST(Concurrency, parallel_handlers_match_serial_answers_from_a_cold_start) {
  const ApiConfig config;
  const auto calls = mixed_calls();
  constexpr int kThreads = 6, kRounds = 3;
  std::vector<std::vector<Response>> seen(kThreads);
  std::atomic<int> ready{0};
  std::vector<std::thread> pool;
  for (int t = 0; t < kThreads; ++t) {
    pool.emplace_back([&, t] {
      ++ready;
      while (ready.load() < kThreads) std::this_thread::yield();  // start together
      for (int round = 0; round < kRounds; ++round) {
        for (size_t i = 0; i < calls.size(); ++i) {
          const auto& call = calls[(i + t) % calls.size()];
          seen[t].push_back(call.handler(call.body, config));
        }
      }
    });
  }
  for (auto& th : pool) th.join();
  std::vector<Response> serial;
  for (const auto& call : calls) serial.push_back(call.handler(call.body, config));
  for (int t = 0; t < kThreads; ++t) {
    ASSERT_EQ(seen[t].size(), calls.size() * kRounds);
    for (size_t k = 0; k < seen[t].size(); ++k) {
      const auto& expected = serial[(k % calls.size() + t) % calls.size()];
      EXPECT_EQ(seen[t][k].status, expected.status) << "thread " << t << " call " << k;
      EXPECT_EQ(seen[t][k].body, expected.body) << "thread " << t << " call " << k;
    }
  }
}

TEST(Concurrency, threaded_batch_equals_one_thread_batch) {
  std::string body = R"({"requests":[)";
  for (int a = 1; a <= 6; ++a) {
    for (int b = 1; b <= 6; ++b)
      body += "{\"sides\":[" + std::to_string(a) + "," + std::to_string(b) + ",2]},";
  }
  body += R"("not an object"]})";
  ApiConfig one, many;
  one.batch_threads = 1;
  many.batch_threads = 4;
  many.workers = std::make_shared<qp::api::WorkerPool>(3);  // shared by the three batches
  const Response serial = qp::api::handle_batch(body, one);
  ASSERT_EQ(serial.status, 200);
  std::vector<Response> parallel(3);
  std::vector<std::thread> pool;
  for (auto& r : parallel) pool.emplace_back([&] { r = qp::api::handle_batch(body, many); });
  for (auto& th : pool) th.join();
  for (const auto& r : parallel) {
    EXPECT_EQ(r.status, 200);
    EXPECT_EQ(r.body, serial.body);
  }
  EXPECT_LE(many.workers->started(), 3u);
}

// Many callers share a pool of two helpers: every index of every run is done exactly once,
// the pool never holds more threads than its capacity, and a run returns only after the
// helpers inside it are out (its task lives on the caller's stack: ASan and TSan would see a
// helper touching it late).
TEST(Concurrency, worker_pool_is_shared_bounded_and_exact) {
  qp::api::WorkerPool pool(2);
  constexpr int kCallers = 8, kRuns = 20, kItems = 64;
  std::vector<std::thread> callers;
  std::atomic<int> wrong{0};
  for (int c = 0; c < kCallers; ++c) {
    callers.emplace_back([&, c] {
      for (int run = 0; run < kRuns; ++run) {
        std::vector<std::atomic<int>> done(kItems);
        std::atomic<int> next{0};
        const std::function<void()> task = [&] {
          for (int i = next++; i < kItems; i = next++) done[i] += 1;
        };
        pool.run(task, (c + run) % 4);  // 0..3 helpers asked, at most 2 given
        for (auto& d : done) wrong += d.load() != 1;
      }
    });
  }
  for (auto& t : callers) t.join();
  EXPECT_EQ(wrong.load(), 0);
  EXPECT_LE(pool.started(), 2u);
  EXPECT_EQ(pool.capacity(), 2u);
  // A pool of none runs everything on the caller.
  qp::api::WorkerPool none(0);
  int count = 0;
  none.run([&] { ++count; }, 3);
  EXPECT_EQ(count, 1);
  EXPECT_EQ(none.started(), 0u);
}

}  // namespace
