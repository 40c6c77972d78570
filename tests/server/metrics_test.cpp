#include "qp/server/metrics.h"

#include <gtest/gtest.h>

namespace {

bool has_line(const std::string& text, const std::string& line) {
  return text.find("\n" + line + "\n") != std::string::npos || text.rfind(line + "\n", 0) == 0;
}

TEST(Metrics, counts_requests_by_route_method_status) {
  qp::server::Metrics m;
  m.request_started();
  m.request_started();
  EXPECT_EQ(m.in_flight(), 2);
  m.request_finished("/v1/batch", "POST", 200, 0.003, true);
  m.request_finished("/v1/batch", "POST", 200, 0.2, true);
  m.request_finished("unmatched", "GET", 400, 0, false);  // never started: gauge unchanged
  EXPECT_EQ(m.in_flight(), 0);
  EXPECT_EQ(m.count("/v1/batch", "POST", 200), 2u);
  const std::string text = m.render();
  EXPECT_TRUE(has_line(text, "# TYPE qp_http_requests_total counter"));
  EXPECT_TRUE(
      has_line(text, R"(qp_http_requests_total{route="/v1/batch",method="POST",status="200"} 2)"));
  EXPECT_TRUE(
      has_line(text, R"(qp_http_requests_total{route="unmatched",method="GET",status="400"} 1)"));
  EXPECT_TRUE(has_line(text, "qp_http_requests_in_flight 0"));
  EXPECT_TRUE(has_line(text, "qp_http_internal_errors_total 0"));
}

TEST(Metrics, histogram_buckets_are_cumulative) {
  qp::server::Metrics m;
  m.request_finished("/healthz", "GET", 200, 0.0005, false);
  m.request_finished("/healthz", "GET", 200, 0.04, false);
  m.request_finished("/healthz", "GET", 200, 30, false);
  const std::string text = m.render();
  EXPECT_TRUE(has_line(text, "# TYPE qp_http_request_duration_seconds histogram"));
  EXPECT_TRUE(
      has_line(text, R"(qp_http_request_duration_seconds_bucket{route="/healthz",le="0.001"} 1)"));
  EXPECT_TRUE(
      has_line(text, R"(qp_http_request_duration_seconds_bucket{route="/healthz",le="0.05"} 2)"));
  EXPECT_TRUE(
      has_line(text, R"(qp_http_request_duration_seconds_bucket{route="/healthz",le="10"} 2)"));
  EXPECT_TRUE(
      has_line(text, R"(qp_http_request_duration_seconds_bucket{route="/healthz",le="+Inf"} 3)"));
  EXPECT_TRUE(has_line(text, R"(qp_http_request_duration_seconds_count{route="/healthz"} 3)"));
}

TEST(Metrics, escapes_label_values) {
  qp::server::Metrics m;
  m.request_finished("a\"b\\c", "GET", 404, 0, false);
  EXPECT_NE(m.render().find(R"(route="a\"b\\c")"), std::string::npos);
}

}  // namespace
