#include "qp/server/metrics.h"

#include <cstdio>

#include "qp/core/selection_cache.h"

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

}  // namespace

void Metrics::request_started() {
  std::lock_guard lock(mutex_);
  ++in_flight_;
}

void Metrics::request_finished(const std::string& route, const std::string& method, int status,
                               double seconds, bool started) {
  std::lock_guard lock(mutex_);
  if (started) --in_flight_;
  ++requests_[{route, method, status}];
  Histogram& h = latency_[route];
  for (size_t i = 0; i < kBuckets.size(); ++i) {
    if (seconds <= kBuckets[i]) ++h.buckets[i];
  }
  ++h.count;
  h.sum += seconds;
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
    const std::string l = "route=\"" + label_value(route) + "\"";
    for (size_t i = 0; i < kBuckets.size(); ++i) {
      out += "qp_http_request_duration_seconds_bucket{" + l + ",le=\"" + number(kBuckets[i]) +
             "\"} " + std::to_string(h.buckets[i]) + "\n";
    }
    out += "qp_http_request_duration_seconds_bucket{" + l + ",le=\"+Inf\"} " +
           std::to_string(h.count) + "\n";
    out += "qp_http_request_duration_seconds_sum{" + l + "} " + number(h.sum) + "\n";
    out += "qp_http_request_duration_seconds_count{" + l + "} " + std::to_string(h.count) + "\n";
  }
  out += "# HELP qp_http_requests_in_flight Requests being handled now.\n";
  out += "# TYPE qp_http_requests_in_flight gauge\n";
  out += "qp_http_requests_in_flight " + std::to_string(in_flight_) + "\n";
  out +=
      "# HELP qp_http_internal_errors_total Requests answered by the last-resort handler (500).\n";
  out += "# TYPE qp_http_internal_errors_total counter\n";
  out += "qp_http_internal_errors_total " + std::to_string(internal_errors_) + "\n";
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
