#pragma once
// Admission of compute requests: who may compute now, counted in cores.
//
// Every /v1 POST is priced before it runs (api::request_cost: expected work and the threads it
// uses) and waits in one of two lanes:
//  - small: expected work up to AdmissionConfig::small_cost_us (an editor's patch, a Blender
//    hole). Small requests go first, and `small_reserved` of the cores are theirs alone, so a
//    small request waits at most behind other small ones, never behind a heavy one.
//  - heavy: everything else. Heavy requests together hold at most cores - small_reserved, in
//    arrival order. They are not starved: one that has waited `heavy_wait` goes before the
//    small ones for the next core it may take.
// A request asks for as many cores as it would run threads (a batch's workers, a two-thread
// positions solve) and is granted between one and that many, as many as are free: it then
// runs that many threads, so `cores` bounds the threads computing at once.
// Every wait ends at the request's deadline: no grant by then is an answer of its own (503
// deadline_exceeded from the server). A heavy request is also refused as soon as it is clear
// that it cannot finish in time: when the time it is expected to take (its priced work times
// the seconds per unit of work heavy requests have lately taken, learned from their answers)
// is more than what is left of its deadline, at arrival or when its turn comes. Under
// overload a first-come-first-served queue with deadlines otherwise computes requests that
// have waited so long that their answer comes too late, and finishes none.

#include <array>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <mutex>
#include <optional>

#include "qp/core/deadline.h"

namespace qp::server {

enum class Lane { kSmall = 0, kHeavy = 1 };
inline constexpr int kLaneCount = 2;
/// "small" or "heavy" (the metrics' lane label).
const char* lane_name(Lane lane);

struct AdmissionConfig {
  unsigned cores = 4;             ///< --max-compute: threads computing at once, over all requests
  unsigned small_reserved = 1;    ///< --small-reserve: cores only small requests take (< cores)
  double small_cost_us = 25'000;  ///< --small-cost: expected work of the largest small request
  /// --heavy-wait: a heavy request waiting this long goes before small ones.
  std::chrono::milliseconds heavy_wait{1000};
};

class Admission {
 public:
  /// Cores held by one request; given back when it is destroyed.
  class Ticket {
   public:
    Ticket(Ticket&& other) noexcept;
    Ticket& operator=(Ticket&& other) noexcept;  ///< gives back its own cores first
    Ticket(const Ticket&) = delete;
    ~Ticket();
    unsigned cores() const { return cores_; }
    Lane lane() const { return lane_; }

   private:
    friend class Admission;
    Ticket(Admission* owner, Lane lane, unsigned cores, double work_us)
        : owner_(owner), lane_(lane), cores_(cores), work_us_(work_us) {}
    Admission* owner_;
    Lane lane_;
    unsigned cores_;
    double work_us_;
  };

  /// What acquire() gives: a ticket, or nothing when the deadline passed first, and the time
  /// waited either way.
  struct Outcome {
    std::optional<Ticket> ticket;
    double waited_seconds = 0;
  };

  /// Per lane: requests waiting, cores held, and the expected work (us) of both.
  struct Snapshot {
    std::array<std::size_t, kLaneCount> queued{};
    std::array<unsigned, kLaneCount> cores_in_use{};
    std::array<double, kLaneCount> queued_work_us{};
    std::array<double, kLaneCount> running_work_us{};
    unsigned cores = 0;
    unsigned small_reserved = 0;
  };

  /// `config.small_reserved` is lowered to cores - 1 when it would leave heavy requests none.
  explicit Admission(AdmissionConfig config);
  Admission(const Admission&) = delete;
  Admission& operator=(const Admission&) = delete;

  /// The lane of a request of this expected work.
  Lane lane_for(double work_us) const;
  /// Waits for between one and `want` cores in `lane` until `deadline` (or, heavy, until it
  /// is clear the request cannot finish by then).
  Outcome acquire(Lane lane, unsigned want, double work_us, const Deadline& deadline);
  /// A request of `lane` priced at `work_us` took `seconds` to compute (a complete answer):
  /// feeds the expected duration of the next ones.
  void observe(Lane lane, double work_us, double seconds);
  /// Seconds a request of this lane and work is expected to take now; 0 while too few
  /// requests have been observed.
  double expected_seconds(Lane lane, double work_us) const;

  Snapshot snapshot() const;
  /// A Retry-After for a request of `lane` that could not be served in time: the work queued
  /// and running in its lane spread over the cores it may use, in whole seconds, 1 to 60.
  int retry_after_seconds(Lane lane) const;
  const AdmissionConfig& config() const { return config_; }

 private:
  struct Waiter {
    Waiter(Lane l, unsigned w, double work, Deadline::Clock::time_point t, const Deadline& d)
        : lane(l), want(w), work_us(work), since(t), deadline(d) {}
    Lane lane;
    unsigned want;
    double work_us;
    Deadline::Clock::time_point since;
    Deadline deadline;
    unsigned granted = 0;   // cores handed over; 0 while waiting
    bool hopeless = false;  // refused at its turn: it could not finish in time
    std::condition_variable turn;
  };

  // Would a request of this lane and work, starting at `now`, miss `deadline`?
  bool hopeless_locked(Lane lane, double work_us, const Deadline& deadline,
                       Deadline::Clock::time_point now) const;

  void release(Lane lane, unsigned cores, double work_us);
  // Hands free cores to waiters (caller holds mutex_).
  void grant_locked(Deadline::Clock::time_point now);
  unsigned heavy_cap() const { return config_.cores - config_.small_reserved; }

  AdmissionConfig config_;
  mutable std::mutex mutex_;
  std::array<std::deque<Waiter*>, kLaneCount> queues_;
  std::array<unsigned, kLaneCount> in_use_{};
  std::array<double, kLaneCount> queued_work_{};
  std::array<double, kLaneCount> running_work_{};
  // Seconds per microsecond of priced work, by lane (moving average of complete answers).
  std::array<double, kLaneCount> seconds_per_work_us_{};
  std::array<unsigned, kLaneCount> observed_{};
};

}  // namespace qp::server
