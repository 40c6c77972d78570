#include "qp/server/config.h"

#include <gtest/gtest.h>

#include <map>

namespace {

using qp::server::parse_config;

auto env(std::map<std::string, std::string> vars) {
  return [vars = std::move(vars)](const char* name) -> const char* {
    auto it = vars.find(name);
    return it == vars.end() ? nullptr : it->second.c_str();
  };
}

TEST(ServerConfig, defaults_are_loopback_8080) {
  auto out = parse_config({}, env({}));
  ASSERT_TRUE(out.error.empty()) << out.error;
  EXPECT_EQ(out.config.host, "127.0.0.1");
  EXPECT_EQ(out.config.port, 8080);
  EXPECT_TRUE(out.config.cors_origins.empty());
  EXPECT_EQ(out.config.log_level, "info");
  EXPECT_GT(out.config.max_body_bytes, 0u);
  EXPECT_FALSE(out.help);
}

TEST(ServerConfig, environment_then_flags) {
  auto out = parse_config({"--threads", "3", "--max-total=500"},
                          env({{"PORT", "9001"},
                               {"QP_THREADS", "7"},
                               {"SPDLOG_LEVEL", "warn"},
                               {"QP_CORS_ORIGINS", "http://a.example, http://b.example"}}));
  ASSERT_TRUE(out.error.empty()) << out.error;
  EXPECT_EQ(out.config.port, 9001);
  EXPECT_EQ(out.config.threads, 3u);
  EXPECT_EQ(out.config.api.limits.max_total, 500);
  EXPECT_EQ(out.config.log_level, "warn");
  EXPECT_EQ(out.config.cors_origins,
            (std::vector<std::string>{"http://a.example", "http://b.example"}));
  EXPECT_EQ(parse_config({"--port", "8081"}, env({{"PORT", "9001"}})).config.port, 8081);
}

TEST(ServerConfig, timeouts_take_decimal_seconds) {
  auto out = parse_config({"--read-timeout", "0.25", "--write-timeout", "2"}, env({}));
  ASSERT_TRUE(out.error.empty()) << out.error;
  EXPECT_EQ(out.config.read_timeout.count(), 250);
  EXPECT_EQ(out.config.write_timeout.count(), 2000);
}

TEST(ServerConfig, bad_values_are_errors_not_exits) {
  for (const auto& args : std::vector<std::vector<std::string>>{{"--port", "65536"},
                                                                {"--port", "-1"},
                                                                {"--port", "80x"},
                                                                {"--port"},
                                                                {"--threads", "0"},
                                                                {"--max-body-bytes", "1e9"},
                                                                {"--read-timeout", "0"},
                                                                {"--read-timeout", "nan"},
                                                                {"--log-level", "loud"},
                                                                {"--max-sides", "1"},
                                                                {"--deadline", "0"},
                                                                {"--deadline", "soon"},
                                                                {"--small-cost", "-1"},
                                                                {"--small-reserve", "x"},
                                                                {"--heavy-wait", "0"},
                                                                {"--bogus", "1"},
                                                                {"positional"}}) {
    auto out = parse_config(args, env({}));
    EXPECT_FALSE(out.error.empty()) << args[0];
  }
  auto out = parse_config({}, env({{"PORT", "http"}}));
  EXPECT_NE(out.error.find("PORT"), std::string::npos) << out.error;
}

TEST(ServerConfig, help_lists_every_flag) {
  EXPECT_TRUE(parse_config({"--help"}, env({})).help);
  EXPECT_TRUE(parse_config({"-h"}, env({})).help);
  const std::string text = qp::server::usage();
  for (const char* flag : {"--host",
                           "--port",
                           "--threads",
                           "--max-body-bytes",
                           "--max-total",
                           "--max-sides",
                           "--max-batch",
                           "--read-timeout",
                           "--write-timeout",
                           "--log-level",
                           "--static-dir",
                           "--cors-origins",
                           "--max-compute",
                           "--small-reserve",
                           "--small-cost",
                           "--heavy-wait",
                           "--deadline",
                           "--batch-threads",
                           "--batch-budget",
                           "--cache-size",
                           "--ilp",
                           "--keep-alive-timeout",
                           "--keep-alive-max",
                           "PORT",
                           "QP_DEADLINE",
                           "QP_SMALL_COST",
                           "SPDLOG_LEVEL"}) {
    EXPECT_NE(text.find(flag), std::string::npos) << flag;
  }
}

}  // namespace

namespace {

TEST(ServerConfig, cache_size_sets_or_turns_off_the_selection_cache) {
  auto def = parse_config({}, env({}));
  ASSERT_TRUE(def.config.api.selection_cache);
  EXPECT_EQ(def.config.api.selection_cache->stats().capacity, qp::SelectionCache::kDefaultCapacity);
  auto small = parse_config({"--cache-size", "10"}, env({}));
  ASSERT_TRUE(small.error.empty()) << small.error;
  ASSERT_TRUE(small.config.api.selection_cache);
  EXPECT_EQ(small.config.api.selection_cache->stats().capacity, 10u);
  auto off = parse_config({}, env({{"QP_CACHE_SIZE", "0"}}));
  ASSERT_TRUE(off.error.empty()) << off.error;
  EXPECT_FALSE(off.config.api.selection_cache);
  EXPECT_FALSE(parse_config({"--cache-size", "-1"}, env({})).error.empty());
  EXPECT_FALSE(parse_config({"--cache-size", "lots"}, env({})).error.empty());
}

}  // namespace

namespace {

TEST(ServerConfig, deadline_and_admission_settings) {
  auto def = parse_config({}, env({}));
  ASSERT_TRUE(def.error.empty()) << def.error;
  EXPECT_EQ(def.config.deadline.count(), 10'000);
  EXPECT_EQ(def.config.max_compute, 4u);
  EXPECT_EQ(def.config.small_reserve, 1u);
  EXPECT_EQ(def.config.small_cost_us, 25'000);
  EXPECT_EQ(def.config.heavy_wait.count(), 1000);
  auto set = parse_config({"--deadline", "2.5", "--small-cost=500", "--heavy-wait", "0.2"},
                          env({{"QP_DEADLINE", "30"}, {"QP_SMALL_RESERVE", "2"}}));
  ASSERT_TRUE(set.error.empty()) << set.error;
  EXPECT_EQ(set.config.deadline.count(), 2500);  // the flag wins over QP_DEADLINE
  EXPECT_EQ(set.config.small_reserve, 2u);
  EXPECT_EQ(set.config.small_cost_us, 500);
  EXPECT_EQ(set.config.heavy_wait.count(), 200);
}

TEST(ServerConfig, batch_threads_size_one_shared_pool) {
  auto def = parse_config({}, env({}));
  ASSERT_TRUE(def.config.api.workers);
  EXPECT_EQ(def.config.api.workers->capacity(), 1u);  // two threads a batch: itself + one
  auto four = parse_config({"--batch-threads", "4"}, env({}));
  ASSERT_TRUE(four.config.api.workers);
  EXPECT_EQ(four.config.api.workers->capacity(), 3u);
  // Copies of the config (one per route) share the pool.
  qp::api::ApiConfig copy = four.config.api;
  EXPECT_EQ(copy.workers.get(), four.config.api.workers.get());
}

}  // namespace

namespace {

TEST(ServerConfig, ilp_chooses_the_exact_solver_first_or_glpk) {
  EXPECT_FALSE(parse_config({}, env({})).config.ilp_glpk);
  auto glpk = parse_config({"--ilp", "glpk"}, env({}));
  ASSERT_TRUE(glpk.error.empty()) << glpk.error;
  EXPECT_TRUE(glpk.config.ilp_glpk);
  auto from_env = parse_config({}, env({{"QP_ILP", "glpk"}}));
  ASSERT_TRUE(from_env.error.empty()) << from_env.error;
  EXPECT_TRUE(from_env.config.ilp_glpk);
  EXPECT_FALSE(parse_config({"--ilp", "exact"}, env({{"QP_ILP", "glpk"}})).config.ilp_glpk);
  EXPECT_NE(parse_config({"--ilp", "cplex"}, env({})).error.find("ilp"), std::string::npos);
}

}  // namespace
