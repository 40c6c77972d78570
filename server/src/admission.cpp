#include "qp/server/admission.h"

#include <algorithm>
#include <cmath>

namespace qp::server {

const char* lane_name(Lane lane) { return lane == Lane::kSmall ? "small" : "heavy"; }

Admission::Ticket::Ticket(Ticket&& other) noexcept
    : owner_(other.owner_), lane_(other.lane_), cores_(other.cores_), work_us_(other.work_us_) {
  other.owner_ = nullptr;
}

Admission::Ticket& Admission::Ticket::operator=(Ticket&& other) noexcept {
  if (this != &other) {
    if (owner_) owner_->release(lane_, cores_, work_us_);
    owner_ = other.owner_;
    lane_ = other.lane_;
    cores_ = other.cores_;
    work_us_ = other.work_us_;
    other.owner_ = nullptr;
  }
  return *this;
}

Admission::Ticket::~Ticket() {
  if (owner_) owner_->release(lane_, cores_, work_us_);
}

Admission::Admission(AdmissionConfig config) : config_(config) {
  config_.cores = std::max(1u, config_.cores);
  config_.small_reserved = std::min(config_.small_reserved, config_.cores - 1);
}

Lane Admission::lane_for(double work_us) const {
  return work_us <= config_.small_cost_us ? Lane::kSmall : Lane::kHeavy;
}

namespace {
// Observations before expected durations are used, the weight of the newest one, and the
// share of the expected duration that must fit in what is left of a deadline (the estimate is
// a mean: a request a little over it may still make it).
constexpr unsigned kWarmup = 3;
constexpr double kNewest = 0.25;
constexpr double kMustFit = 0.8;
}  // namespace

void Admission::observe(Lane lane, double work_us, double seconds) {
  if (work_us <= 0 || !(seconds >= 0)) return;
  std::lock_guard lock(mutex_);
  const int l = static_cast<int>(lane);
  const double rate = seconds / work_us;
  seconds_per_work_us_[l] =
      observed_[l] == 0 ? rate : (1 - kNewest) * seconds_per_work_us_[l] + kNewest * rate;
  ++observed_[l];
}

double Admission::expected_seconds(Lane lane, double work_us) const {
  std::lock_guard lock(mutex_);
  const int l = static_cast<int>(lane);
  return observed_[l] < kWarmup ? 0 : work_us * seconds_per_work_us_[l];
}

bool Admission::hopeless_locked(Lane lane, double work_us, const Deadline& deadline,
                                Deadline::Clock::time_point now) const {
  const int l = static_cast<int>(lane);
  if (lane != Lane::kHeavy || !deadline.is_set() || observed_[l] < kWarmup) return false;
  const double left = std::chrono::duration<double>(deadline.at() - now).count();
  return kMustFit * work_us * seconds_per_work_us_[l] > left;
}

void Admission::grant_locked(Deadline::Clock::time_point now) {
  auto& small = queues_[static_cast<int>(Lane::kSmall)];
  auto& heavy = queues_[static_cast<int>(Lane::kHeavy)];
  for (;;) {
    const unsigned used = in_use_[0] + in_use_[1];
    if (used >= config_.cores) return;
    const unsigned free = config_.cores - used;
    const unsigned heavy_room =
        heavy_cap() > in_use_[1] ? heavy_cap() - in_use_[1] : 0;  // shared cores heavy may take
    const bool heavy_aged =
        !heavy.empty() && heavy_room > 0 && now - heavy.front()->since >= config_.heavy_wait;
    Waiter* next = nullptr;
    unsigned room = free;
    if (!small.empty() && !heavy_aged) {
      next = small.front();
      small.pop_front();
    } else if (!heavy.empty() && heavy_room > 0) {
      next = heavy.front();
      heavy.pop_front();
      room = std::min(free, heavy_room);
      if (hopeless_locked(Lane::kHeavy, next->work_us, next->deadline, now)) {
        // Its turn came too late: refuse it now and give the core to the next one.
        next->hopeless = true;
        queued_work_[1] -= next->work_us;
        next->turn.notify_one();
        continue;
      }
    } else {
      return;
    }
    const int l = static_cast<int>(next->lane);
    next->granted = std::min(next->want, room);
    in_use_[l] += next->granted;
    queued_work_[l] -= next->work_us;
    running_work_[l] += next->work_us;
    next->turn.notify_one();  // under the lock: `next` lives on its waiter's stack
  }
}

Admission::Outcome Admission::acquire(Lane lane, unsigned want, double work_us,
                                      const Deadline& deadline) {
  const auto start = Deadline::Clock::now();
  const int l = static_cast<int>(lane);
  Waiter me{lane, std::max(1u, want), work_us, start, deadline};
  std::unique_lock lock(mutex_);
  if (hopeless_locked(lane, work_us, deadline, start)) return Outcome{};  // cannot make it
  queues_[l].push_back(&me);
  queued_work_[l] += work_us;
  grant_locked(start);
  auto waited = [&] {
    return std::chrono::duration<double>(Deadline::Clock::now() - start).count();
  };
  while (me.granted == 0 && !me.hopeless) {
    if (!deadline.is_set()) {
      me.turn.wait(lock);
      continue;
    }
    if (me.turn.wait_until(lock, deadline.at()) == std::cv_status::timeout && me.granted == 0 &&
        !me.hopeless) {
      // Leaving frees nothing: a request waits only while no core it may take is free.
      auto& q = queues_[l];
      q.erase(std::find(q.begin(), q.end(), &me));
      queued_work_[l] -= work_us;
      Outcome out;
      out.waited_seconds = waited();
      return out;
    }
  }
  if (me.hopeless) {  // refused at its turn (grant_locked took it off the queue)
    Outcome out;
    out.waited_seconds = waited();
    return out;
  }
  Outcome out;
  out.ticket.emplace(Ticket(this, lane, me.granted, work_us));
  out.waited_seconds = waited();
  return out;
}

void Admission::release(Lane lane, unsigned cores, double work_us) {
  std::lock_guard lock(mutex_);
  const int l = static_cast<int>(lane);
  in_use_[l] -= cores;
  running_work_[l] -= work_us;
  grant_locked(Deadline::Clock::now());
}

Admission::Snapshot Admission::snapshot() const {
  std::lock_guard lock(mutex_);
  Snapshot s;
  for (int l = 0; l < kLaneCount; ++l) {
    s.queued[l] = queues_[l].size();
    s.cores_in_use[l] = in_use_[l];
    s.queued_work_us[l] = std::max(0.0, queued_work_[l]);
    s.running_work_us[l] = std::max(0.0, running_work_[l]);
  }
  s.cores = config_.cores;
  s.small_reserved = config_.small_reserved;
  return s;
}

int Admission::retry_after_seconds(Lane lane) const {
  const Snapshot s = snapshot();
  const int l = static_cast<int>(lane);
  const unsigned cores = lane == Lane::kSmall ? s.cores : s.cores - s.small_reserved;
  const double seconds = (s.queued_work_us[l] + s.running_work_us[l]) / 1e6 / std::max(1u, cores);
  return static_cast<int>(std::clamp(std::ceil(seconds), 1.0, 60.0));
}

}  // namespace qp::server
