#include "qp/server/metrics.h"

#include <cstdio>

#include "qp/core/select/selection_cache.h"

namespace qp::server {
namespace {

// Label values are route paths and methods we chose, but escape anyway (\, ", newline).
std::string label_value(const std::string& v) {
  std::string out;
  for (char c : v) {
    if (c == '\\' || c == '"') out += '\\';
    if (c == '\n') {
      out += "\\n";
      continue;
    }
    out += c;
  }
  return out;
}

std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

// One histogram's lines; `labels` are its own labels (`name="value"`, or empty).
void render_histogram(std::string& out, const std::string& name, const std::string& labels,
                      const std::array<std::uint64_t, Metrics::kBuckets.size()>& buckets,
                      std::uint64_t count, double sum) {
  const std::string before_le = labels.empty() ? std::string() : labels + ",";
  const std::string own = labels.empty() ? std::string() : "{" + labels + "}";
  for (size_t i = 0; i < Metrics::kBuckets.size(); ++i) {
    out += name + "_bucket{" + before_le + "le=\"" + number(Metrics::kBuckets[i]) + "\"} " +
           std::to_string(buckets[i]) + "\n";
  }
  out += name + "_bucket{" + before_le + "le=\"+Inf\"} " + std::to_string(count) + "\n";
  out += name + "_sum" + own + " " + number(sum) + "\n";
  out += name + "_count" + own + " " + std::to_string(count) + "\n";
}

}  // namespace

void Metrics::Histogram::add(double seconds) {
  for (size_t i = 0; i < kBuckets.size(); ++i) {
    if (seconds <= kBuckets[i]) ++buckets[i];
  }
  ++count;
  sum += seconds;
}

void Metrics::request_started() {
  std::lock_guard lock(mutex_);
  ++in_flight_;
}

void Metrics::request_finished(const std::string& route, const std::string& method, int status,
                               double seconds, bool started) {
  std::lock_guard lock(mutex_);
  if (started) --in_flight_;
  ++requests_[{route, method, status}];
  latency_[route].add(seconds);
}

void Metrics::admission_waited(Lane lane, double seconds, bool admitted) {
  std::lock_guard lock(mutex_);
  const int l = static_cast<int>(lane);
  admission_wait_[l].add(seconds);
  if (!admitted) ++admission_rejected_[l];
}

void Metrics::deadline_exceeded(const std::string& stage) {
  std::lock_guard lock(mutex_);
  ++deadline_exceeded_[stage];
}

std::uint64_t Metrics::deadline_count(const std::string& stage) const {
  std::lock_guard lock(mutex_);
  auto it = deadline_exceeded_.find(stage);
  return it == deadline_exceeded_.end() ? 0 : it->second;
}

void Metrics::internal_error() {
  std::lock_guard lock(mutex_);
  ++internal_errors_;
}

std::int64_t Metrics::in_flight() const {
  std::lock_guard lock(mutex_);
  return in_flight_;
}

std::uint64_t Metrics::internal_errors() const {
  std::lock_guard lock(mutex_);
  return internal_errors_;
}

std::uint64_t Metrics::count(const std::string& route, const std::string& method,
                             int status) const {
  std::lock_guard lock(mutex_);
  auto it = requests_.find({route, method, status});
  return it == requests_.end() ? 0 : it->second;
}

std::string Metrics::render() const {
  std::lock_guard lock(mutex_);
  std::string out;
  out += "# HELP qp_http_requests_total HTTP requests answered, by route, method and status.\n";
  out += "# TYPE qp_http_requests_total counter\n";
  for (const auto& [key, n] : requests_) {
    const auto& [route, method, status] = key;
    out += "qp_http_requests_total{route=\"" + label_value(route) + "\",method=\"" +
           label_value(method) + "\",status=\"" + std::to_string(status) + "\"} " +
           std::to_string(n) + "\n";
  }
  out += "# HELP qp_http_request_duration_seconds Time from routing to the response, by route.\n";
  out += "# TYPE qp_http_request_duration_seconds histogram\n";
  for (const auto& [route, h] : latency_) {
    render_histogram(out, "qp_http_request_duration_seconds",
                     "route=\"" + label_value(route) + "\"", h.buckets, h.count, h.sum);
  }
  out += "# HELP qp_http_requests_in_flight Requests being handled now.\n";
  out += "# TYPE qp_http_requests_in_flight gauge\n";
  out += "qp_http_requests_in_flight " + std::to_string(in_flight_) + "\n";
  out +=
      "# HELP qp_http_internal_errors_total Requests answered by the last-resort handler (500).\n";
  out += "# TYPE qp_http_internal_errors_total counter\n";
  out += "qp_http_internal_errors_total " + std::to_string(internal_errors_) + "\n";
  out +=
      "# HELP qp_admission_wait_seconds Time compute requests waited for cores, by lane "
      "(admitted or not).\n";
  out += "# TYPE qp_admission_wait_seconds histogram\n";
  for (int l = 0; l < kLaneCount; ++l) {
    const Histogram& h = admission_wait_[l];
    render_histogram(out, "qp_admission_wait_seconds",
                     std::string("lane=\"") + lane_name(static_cast<Lane>(l)) + "\"", h.buckets,
                     h.count, h.sum);
  }
  out +=
      "# HELP qp_admission_rejected_total Compute requests whose deadline passed while they "
      "waited for cores (answered 503 deadline_exceeded), by lane.\n";
  out += "# TYPE qp_admission_rejected_total counter\n";
  for (int l = 0; l < kLaneCount; ++l) {
    out += std::string("qp_admission_rejected_total{lane=\"") + lane_name(static_cast<Lane>(l)) +
           "\"} " + std::to_string(admission_rejected_[l]) + "\n";
  }
  out +=
      "# HELP qp_deadline_exceeded_total Answers 503 deadline_exceeded, by stage (queue: no "
      "core in time; compute: the work stopped at the deadline).\n";
  out += "# TYPE qp_deadline_exceeded_total counter\n";
  for (const char* stage : {"queue", "compute"}) {
    auto it = deadline_exceeded_.find(stage);
    out += std::string("qp_deadline_exceeded_total{stage=\"") + stage + "\"} " +
           std::to_string(it == deadline_exceeded_.end() ? 0 : it->second) + "\n";
  }
  return out;
}

std::string render_admission_metrics(const Admission::Snapshot& s) {
  std::string out;
  out += "# HELP qp_admission_queue_depth Compute requests waiting for cores now, by lane.\n";
  out += "# TYPE qp_admission_queue_depth gauge\n";
  for (int l = 0; l < kLaneCount; ++l) {
    out += std::string("qp_admission_queue_depth{lane=\"") + lane_name(static_cast<Lane>(l)) +
           "\"} " + std::to_string(s.queued[l]) + "\n";
  }
  out += "# HELP qp_admission_cores_in_use Cores held by computing requests now, by lane.\n";
  out += "# TYPE qp_admission_cores_in_use gauge\n";
  for (int l = 0; l < kLaneCount; ++l) {
    out += std::string("qp_admission_cores_in_use{lane=\"") + lane_name(static_cast<Lane>(l)) +
           "\"} " + std::to_string(s.cores_in_use[l]) + "\n";
  }
  out += "# HELP qp_admission_cores Cores compute requests may use at once (--max-compute).\n";
  out += "# TYPE qp_admission_cores gauge\nqp_admission_cores " + std::to_string(s.cores) + "\n";
  out +=
      "# HELP qp_admission_reserved_cores Cores only small requests may use (--small-reserve).\n";
  out += "# TYPE qp_admission_reserved_cores gauge\nqp_admission_reserved_cores " +
         std::to_string(s.small_reserved) + "\n";
  return out;
}

std::string render_cache_metrics(const SelectionCache* cache) {
  const SelectionCacheStats st = cache ? cache->stats() : SelectionCacheStats{};
  std::string out;
  auto metric = [&out](const char* name, const char* type, const char* help, std::uint64_t value) {
    out += std::string("# HELP ") + name + " " + help + "\n# TYPE " + name + " " + type + "\n" +
           name + " " + std::to_string(value) + "\n";
  };
  metric("qp_selection_cache_hits_total", "counter", "Default selections answered from the cache.",
         st.hits);
  metric("qp_selection_cache_misses_total", "counter",
         "Default selections computed (cache on, not found).", st.misses);
  metric("qp_selection_cache_evictions_total", "counter",
         "Entries dropped to stay within the capacity.", st.evictions);
  metric("qp_selection_cache_entries", "gauge", "Entries held now.", st.size);
  metric("qp_selection_cache_capacity", "gauge", "Capacity of the cache; 0 = off.", st.capacity);
  return out;
}

}  // namespace qp::server
