// Admission in cores, by lane: who gets a core when, and what the deadline does to a wait.
// Waiting requests are threads blocked in acquire(); the tests wait until snapshot() shows
// them queued, so the order of events is fixed, not timed.
#include "qp/server/admission.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

namespace {

using qp::Deadline;
using qp::server::Admission;
using qp::server::AdmissionConfig;
using qp::server::Lane;
using namespace std::chrono_literals;

AdmissionConfig config(unsigned cores, unsigned reserved, std::chrono::milliseconds heavy_wait) {
  AdmissionConfig c;
  c.cores = cores;
  c.small_reserved = reserved;
  c.small_cost_us = 1000;
  c.heavy_wait = heavy_wait;
  return c;
}

// How long the waits below give a thread to reach a state: only a broken run comes near it.
constexpr auto kStateLimit = 120s;

// Waits until `lane` has `n` requests queued.
void wait_queued(const Admission& a, Lane lane, std::size_t n) {
  const auto start = std::chrono::steady_clock::now();
  while (a.snapshot().queued[static_cast<int>(lane)] != n &&
         std::chrono::steady_clock::now() - start < kStateLimit) {
    std::this_thread::sleep_for(1ms);
  }
  ASSERT_EQ(a.snapshot().queued[static_cast<int>(lane)], n);
}

// Waits until `n` requests have been granted.
void wait_granted(const std::vector<int>& order, std::mutex& m, std::size_t n) {
  const auto start = std::chrono::steady_clock::now();
  while (std::chrono::steady_clock::now() - start < kStateLimit) {
    {
      std::lock_guard lock(m);
      if (order.size() >= n) return;
    }
    std::this_thread::sleep_for(1ms);
  }
  std::lock_guard lock(m);
  ASSERT_GE(order.size(), n);
}

// A request waiting in its own thread; records the order in which requests got their cores.
class Waiting {
 public:
  Waiting(Admission& a, Lane lane, unsigned want, std::vector<int>& order, std::mutex& m, int id)
      : thread_([&a, lane, want, &order, &m, id, this] {
          auto outcome = a.acquire(lane, want, 1, Deadline());
          {
            std::lock_guard lock(m);
            order.push_back(id);
          }
          cores_ = outcome.ticket->cores();
          while (!release_) std::this_thread::sleep_for(1ms);
        }) {}
  ~Waiting() {
    release_ = true;
    thread_.join();
  }
  void release() { release_ = true; }
  unsigned cores() const { return cores_; }

 private:
  std::atomic<bool> release_{false};
  std::atomic<unsigned> cores_{0};
  std::thread thread_;
};

TEST(ServerAdmission, lanes_by_expected_work) {
  Admission a(config(4, 1, 1000ms));
  EXPECT_EQ(a.lane_for(30), Lane::kSmall);
  EXPECT_EQ(a.lane_for(1000), Lane::kSmall);
  EXPECT_EQ(a.lane_for(1000.5), Lane::kHeavy);
  EXPECT_STREQ(qp::server::lane_name(Lane::kSmall), "small");
  EXPECT_STREQ(qp::server::lane_name(Lane::kHeavy), "heavy");
}

TEST(ServerAdmission, grants_cores_up_to_what_is_free) {
  Admission a(config(4, 0, 1000ms));
  auto two = a.acquire(Lane::kHeavy, 2, 1, Deadline());
  ASSERT_TRUE(two.ticket);
  EXPECT_EQ(two.ticket->cores(), 2u);
  // Three wanted, two free: two granted at once rather than a wait for the third.
  auto partial = a.acquire(Lane::kHeavy, 3, 1, Deadline());
  ASSERT_TRUE(partial.ticket);
  EXPECT_EQ(partial.ticket->cores(), 2u);
  EXPECT_EQ(a.snapshot().cores_in_use[1], 4u);
  // None free: a request with a deadline gives up when it passes, not before.
  const Deadline soon = Deadline::after(50ms);
  auto none = a.acquire(Lane::kHeavy, 1, 1, soon);
  EXPECT_FALSE(none.ticket);
  EXPECT_TRUE(soon.expired());
  EXPECT_GT(none.waited_seconds, 0);
  EXPECT_EQ(a.snapshot().queued[1], 0u);  // and leaves the queue
  two.ticket.reset();
  EXPECT_EQ(a.snapshot().cores_in_use[1], 2u);
  auto again = a.acquire(Lane::kHeavy, 1, 1, Deadline::after(50ms));
  EXPECT_TRUE(again.ticket);
}

TEST(ServerAdmission, heavy_requests_leave_the_reserved_cores_to_small_ones) {
  Admission a(config(3, 1, 1000ms));
  auto heavy = a.acquire(Lane::kHeavy, 4, 1, Deadline());
  ASSERT_TRUE(heavy.ticket);
  EXPECT_EQ(heavy.ticket->cores(), 2u);  // three cores, one reserved
  // One core is free, but only for small requests.
  auto second = a.acquire(Lane::kHeavy, 1, 1, Deadline::after(30ms));
  EXPECT_FALSE(second.ticket);
  // Granted at once: nothing is released in between, so a request that had to wait would
  // have got no core before its deadline.
  auto small = a.acquire(Lane::kSmall, 1, 1, Deadline::after(30ms));
  ASSERT_TRUE(small.ticket);
  EXPECT_EQ(a.snapshot().cores_in_use[0], 1u);
  // Small requests may also take the shared cores.
  heavy.ticket.reset();
  auto small_wide = a.acquire(Lane::kSmall, 2, 1, Deadline::after(30ms));
  ASSERT_TRUE(small_wide.ticket);
  EXPECT_EQ(small_wide.ticket->cores(), 2u);
}

TEST(ServerAdmission, small_requests_go_first_and_heavy_ones_in_arrival_order) {
  Admission a(config(1, 0, 60'000ms));
  std::vector<int> order;
  std::mutex m;
  auto holder = a.acquire(Lane::kHeavy, 1, 1, Deadline());
  ASSERT_TRUE(holder.ticket);
  std::optional<Waiting> h1, h2, s1;
  h1.emplace(a, Lane::kHeavy, 1, order, m, 1);
  wait_queued(a, Lane::kHeavy, 1);
  h2.emplace(a, Lane::kHeavy, 1, order, m, 2);
  wait_queued(a, Lane::kHeavy, 2);
  s1.emplace(a, Lane::kSmall, 1, order, m, 3);
  wait_queued(a, Lane::kSmall, 1);
  holder.ticket.reset();  // the one core goes to the small request, queued last
  wait_granted(order, m, 1);
  s1->release();
  wait_granted(order, m, 2);
  h1->release();
  wait_granted(order, m, 3);
  h1.reset();
  s1.reset();
  h2.reset();
  EXPECT_EQ(order, (std::vector<int>{3, 1, 2}));
}

TEST(ServerAdmission, a_heavy_request_that_waited_long_goes_before_small_ones) {
  Admission a(config(1, 0, 0ms));  // every waiting heavy request has waited long enough
  std::vector<int> order;
  std::mutex m;
  auto holder = a.acquire(Lane::kSmall, 1, 1, Deadline());
  ASSERT_TRUE(holder.ticket);
  std::optional<Waiting> h, s;
  h.emplace(a, Lane::kHeavy, 1, order, m, 1);
  wait_queued(a, Lane::kHeavy, 1);
  s.emplace(a, Lane::kSmall, 1, order, m, 2);
  wait_queued(a, Lane::kSmall, 1);
  holder.ticket.reset();
  wait_granted(order, m, 1);
  h->release();
  wait_granted(order, m, 2);
  h.reset();
  s.reset();
  EXPECT_EQ(order, (std::vector<int>{1, 2}));
}

TEST(ServerAdmission, reserve_leaves_heavy_requests_a_core_and_retry_after_is_bounded) {
  Admission a(config(2, 5, 1000ms));
  EXPECT_EQ(a.snapshot().small_reserved, 1u);
  auto heavy = a.acquire(Lane::kHeavy, 1, 90e6, Deadline::after(1s));  // 90 s of work
  ASSERT_TRUE(heavy.ticket);
  EXPECT_EQ(a.retry_after_seconds(Lane::kHeavy), 60);
  EXPECT_EQ(a.retry_after_seconds(Lane::kSmall), 1);
  EXPECT_EQ(a.snapshot().running_work_us[1], 90e6);
}

TEST(ServerAdmission, learns_durations_and_refuses_heavy_requests_that_cannot_finish_in_time) {
  Admission a(config(1, 0, 60'000ms));
  EXPECT_EQ(a.expected_seconds(Lane::kHeavy, 1e6), 0);  // nothing learnt yet: no refusals
  auto early = a.acquire(Lane::kHeavy, 1, 1e6, Deadline::after(10ms));
  ASSERT_TRUE(early.ticket);
  early.ticket.reset();
  for (int i = 0; i < 3; ++i) a.observe(Lane::kHeavy, 1e6, 2.0);  // 2 s per 1e6 us of work
  EXPECT_NEAR(a.expected_seconds(Lane::kHeavy, 1e6), 2.0, 1e-9);
  EXPECT_NEAR(a.expected_seconds(Lane::kHeavy, 5e5), 1.0, 1e-9);
  // At arrival: 2 s expected, 1 s left. Refused at once although a core is free.
  auto refused = a.acquire(Lane::kHeavy, 1, 1e6, Deadline::after(1s));
  EXPECT_FALSE(refused.ticket);
  EXPECT_LT(refused.waited_seconds, 0.5);
  // Small requests are never refused for their expected time.
  a.observe(Lane::kSmall, 1, 100.0);
  a.observe(Lane::kSmall, 1, 100.0);
  a.observe(Lane::kSmall, 1, 100.0);
  EXPECT_TRUE(a.acquire(Lane::kSmall, 1, 1, Deadline::after(1s)).ticket);
  // At its turn: 11.25 s of work is refused once less than 9 s (x 0.8) are left. It fitted when
  // it came (10 s left), not when the core freed two seconds later; it is refused then, long
  // before its deadline, and the core goes to the next request.
  auto holder = a.acquire(Lane::kHeavy, 1, 1, Deadline());
  ASSERT_TRUE(holder.ticket);
  std::optional<Admission::Outcome> late, next;
  std::thread t_late([&] { late = a.acquire(Lane::kHeavy, 1, 5.625e6, Deadline::after(10s)); });
  wait_queued(a, Lane::kHeavy, 1);
  std::thread t_next([&] { next = a.acquire(Lane::kHeavy, 1, 1, Deadline()); });
  wait_queued(a, Lane::kHeavy, 2);
  std::this_thread::sleep_for(2s);
  holder.ticket.reset();
  t_late.join();
  t_next.join();
  EXPECT_FALSE(late->ticket);
  EXPECT_LT(late->waited_seconds, 9.5) << "it waited for its deadline instead";
  EXPECT_TRUE(next->ticket);
}

// Many threads through a small admission at once: never more cores in use than there are,
// every request served (no deadlines), and the counters back at zero afterwards.
TEST(ServerAdmission, concurrent_requests_never_oversubscribe) {
  Admission a(config(3, 1, 1ms));
  std::atomic<int> in_use{0}, peak{0}, served{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < 8; ++t) {
    threads.emplace_back([&, t] {
      for (int i = 0; i < 200; ++i) {
        const Lane lane = (t + i) % 3 == 0 ? Lane::kHeavy : Lane::kSmall;
        auto outcome = a.acquire(lane, 1 + (i % 2), 1, Deadline());
        const int now = in_use += static_cast<int>(outcome.ticket->cores());
        int p = peak.load();
        while (now > p && !peak.compare_exchange_weak(p, now)) {
        }
        in_use -= static_cast<int>(outcome.ticket->cores());
        ++served;
      }
    });
  }
  for (auto& t : threads) t.join();
  EXPECT_EQ(served.load(), 1600);
  EXPECT_LE(peak.load(), 3);
  const auto s = a.snapshot();
  EXPECT_EQ(s.cores_in_use[0] + s.cores_in_use[1], 0u);
  EXPECT_EQ(s.queued[0] + s.queued[1], 0u);
}

}  // namespace
