#pragma once
// Request metrics in the Prometheus text format (exposition format 0.0.4).

#include <array>
#include <cstdint>
#include <map>
#include <mutex>
#include <string>
#include <tuple>

#include "qp/server/admission.h"

namespace qp {
class SelectionCache;
}

namespace qp::server {

/// Prometheus lines for the selection cache: hits, misses, evictions, entries and capacity
/// (all 0 when there is no cache).
std::string render_cache_metrics(const SelectionCache* cache);

/// Prometheus gauges of admission now: requests queued and cores held per lane, the cores
/// and the cores reserved for small requests.
std::string render_admission_metrics(const Admission::Snapshot& snapshot);

/// Counters by route, method and status; a latency histogram by route; in-flight requests;
/// how often the last-resort exception handler ran; the admission wait per lane, requests
/// refused for time in the queue, and deadline_exceeded answers by stage. Thread-safe.
class Metrics {
 public:
  /// Upper bounds of the latency buckets, in seconds (+Inf is implied).
  static constexpr std::array<double, 12> kBuckets = {0.001, 0.0025, 0.005, 0.01, 0.025, 0.05,
                                                      0.1,   0.25,   0.5,   1,    2.5,   10};

  void request_started();
  /// `started` says whether request_started() ran for this request (in-flight bookkeeping).
  void request_finished(const std::string& route, const std::string& method, int status,
                        double seconds, bool started);
  void internal_error();
  /// A compute request waited `seconds` in `lane`; `admitted` false: its deadline came first.
  void admission_waited(Lane lane, double seconds, bool admitted);
  /// A 503 deadline_exceeded answer: stage "queue" (no core before the deadline) or
  /// "compute" (the work stopped at the deadline).
  void deadline_exceeded(const std::string& stage);

  std::int64_t in_flight() const;
  std::uint64_t internal_errors() const;
  /// Requests counted so far for this route, method and status.
  std::uint64_t count(const std::string& route, const std::string& method, int status) const;
  std::uint64_t deadline_count(const std::string& stage) const;

  /// The whole exposition.
  std::string render() const;

 private:
  struct Histogram {
    std::array<std::uint64_t, kBuckets.size()> buckets{};
    std::uint64_t count = 0;
    double sum = 0;
    void add(double seconds);
  };
  mutable std::mutex mutex_;
  std::array<Histogram, kLaneCount> admission_wait_;
  std::array<std::uint64_t, kLaneCount> admission_rejected_{};
  std::map<std::string, std::uint64_t> deadline_exceeded_;
  std::map<std::tuple<std::string, std::string, int>, std::uint64_t> requests_;
  std::map<std::string, Histogram> latency_;
  std::int64_t in_flight_ = 0;
  std::uint64_t internal_errors_ = 0;
};

}  // namespace qp::server
