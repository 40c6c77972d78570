// Replays the fuzz seed corpus and every saved fuzz finding through the handlers in the
// ordinary (and sanitizer) builds, with the fuzzers' checks: a finding stays fixed.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "../fuzz/endpoints.h"

namespace {

namespace fs = std::filesystem;

std::string read_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// Runs every file under root/<endpoint>/ and returns how many there were.
int replay(const fs::path& root, const qp::api::ApiConfig& config) {
  int count = 0;
  for (const auto& endpoint : qp::fuzz::endpoint_names()) {
    const fs::path dir = root / endpoint;
    if (!fs::is_directory(dir)) continue;
    for (const auto& entry : fs::directory_iterator(dir)) {
      if (!entry.is_regular_file()) continue;
      const std::string body = read_file(entry.path());
      const auto response = qp::fuzz::call_endpoint(endpoint, body, config);
      EXPECT_EQ(qp::fuzz::check_response(endpoint, response), "")
          << entry.path() << " -> " << response.status << " " << response.body.substr(0, 300);
      ++count;
    }
  }
  return count;
}

TEST(FuzzCorpus, every_seed_gets_a_clean_answer_under_fuzz_limits) {
  EXPECT_GE(replay(QP_FUZZ_DIR "/corpus", qp::fuzz::fuzz_config()), 50);
}

TEST(FuzzCorpus, every_seed_gets_a_clean_answer_under_default_limits) {
  EXPECT_GE(replay(QP_FUZZ_DIR "/corpus", qp::api::ApiConfig{}), 50);
}

TEST(FuzzCorpus, every_saved_finding_gets_a_clean_answer) {
  replay(QP_FUZZ_DIR "/regressions", qp::fuzz::fuzz_config());
  replay(QP_FUZZ_DIR "/regressions", qp::api::ApiConfig{});
}

TEST(FuzzCorpus, seeds_cover_success_and_errors_on_every_endpoint) {
  for (const auto& endpoint : qp::fuzz::endpoint_names()) {
    bool ok = false, error = false;
    for (const auto& entry : fs::directory_iterator(fs::path(QP_FUZZ_DIR "/corpus") / endpoint)) {
      const auto r =
          qp::fuzz::call_endpoint(endpoint, read_file(entry.path()), qp::fuzz::fuzz_config());
      (r.status == 200 ? ok : error) = true;
    }
    EXPECT_TRUE(ok) << endpoint << " has no valid seed";
    EXPECT_TRUE(error) << endpoint << " has no invalid seed";
  }
}

// fuzz_request's seeds and findings: requests for the router.
int replay_requests(const fs::path& dir) {
  int count = 0;
  if (!fs::is_directory(dir)) return count;
  for (const auto& entry : fs::directory_iterator(dir)) {
    const std::string bytes = read_file(entry.path());
    const auto request = qp::fuzz::decode_request(bytes);
    const auto response = qp::fuzz::fuzz_router().dispatch(request);
    EXPECT_EQ(qp::fuzz::check_dispatch(request, response), "")
        << entry.path() << " -> " << response.status << " " << response.body.substr(0, 300);
    ++count;
  }
  return count;
}

TEST(FuzzCorpus, every_request_seed_and_finding_gets_a_clean_answer) {
  EXPECT_GE(replay_requests(QP_FUZZ_DIR "/corpus/request"), 10);
  replay_requests(QP_FUZZ_DIR "/regressions/request");
}

TEST(FuzzChecks, reject_a_server_error_and_a_mismatched_status) {
  qp::api::Response internal{500, R"({"error":{"code":"internal","message":"x"}})"};
  EXPECT_NE(qp::fuzz::check_response("quadrangulate", internal), "");
  qp::api::Response mismatch{400, R"({"error":{"code":"odd_total","message":"x"}})"};
  EXPECT_NE(qp::fuzz::check_response("quadrangulate", mismatch), "");
  qp::api::Response bad_face{200, R"({"mesh":{"vertices":[[0,0,0]],"faces":[[0,0,0,1]]}})"};
  EXPECT_NE(qp::fuzz::check_response("quadrangulate", bad_face), "");
  qp::api::HttpRequest get = qp::fuzz::decode_request("GET\n/v1/patterns?format=svg&x\n\n");
  EXPECT_EQ(get.method, "GET");
  EXPECT_EQ(get.path, "/v1/patterns");
  EXPECT_EQ(get.query.count("format"), 1u);
  EXPECT_EQ(get.query.count("x"), 1u);
  qp::api::Response text_error{404, "not found", "text/plain"};
  EXPECT_NE(qp::fuzz::check_dispatch(get, text_error), "");
  qp::api::Response fine{422, R"({"error":{"code":"odd_total","message":"x"}})"};
  EXPECT_EQ(qp::fuzz::check_response("quadrangulate", fine), "");
}

}  // namespace
