#pragma once
// Server configuration: one struct with defaults, filled from the environment, then flags.

#include <chrono>
#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "qp/api/handlers.h"
#include "qp/api/router.h"

namespace qp::server {

/// Everything the server can be told. Defaults are safe for a loopback deployment.
struct ServerConfig {
  std::string host = "127.0.0.1";
  int port = 8080;         ///< 0 = any free port
  unsigned threads = 128;  ///< HTTP worker threads (one per open connection)
  /// Cores the compute requests (/v1/* POSTs) may use at once: a request takes as many as it
  /// runs threads (a batch's workers, a two-thread positions solve); the others wait. Bounds
  /// CPU and memory (a request of 2000 edges peaks near 200 MB) independently of the
  /// connection count. See admission.h for the lanes.
  unsigned max_compute = 4;
  unsigned small_reserve = 1;  ///< cores only small requests may take (capped at max_compute - 1)
  double small_cost_us = 25'000;  ///< expected work (us) up to which a request is small
  std::chrono::milliseconds heavy_wait{1000};  ///< a heavy request waiting this long goes first
  /// Each /v1 request must be answered within this (from its arrival, the wait for cores
  /// included), else 503 deadline_exceeded; its `deadline_ms` may only shorten it.
  std::chrono::milliseconds deadline{10'000};
  std::size_t max_body_bytes = 1 << 20;
  /// The body limit of POST /v1/network instead of max_body_bytes: a network of max_patches
  /// patches is megabytes of JSON (a 10,000-patch tiling about 0.8 MB, curves' polylines
  /// more).
  std::size_t max_network_body_bytes = 32 << 20;
  std::chrono::milliseconds read_timeout{5000};
  std::chrono::milliseconds write_timeout{5000};
  std::chrono::milliseconds keep_alive_timeout{5000};
  std::size_t keep_alive_max = 100;  ///< requests on one connection before it is closed
  /// The integer programs: the exact solver first where it proves the optimum, GLPK for the
  /// rest (default), or GLPK for every one (same answers; qp/core/select/ilp.h).
  bool ilp_glpk = false;
  std::string log_level = "info";         ///< spdlog level name
  std::string static_dir;                 ///< web editor files; empty = none
  std::vector<std::string> cors_origins;  ///< allowed origins; "*" = any; empty = no CORS
  api::ApiConfig api;                     ///< limits of the API layer
  api::RouteLimits routes;                ///< limits of the routes (batch budget)
};

/// What parsing the command line and environment gives.
struct ConfigOutcome {
  ServerConfig config;
  bool help = false;  ///< --help was asked for: print usage() and exit 0
  std::string error;  ///< non-empty: print it and usage(), exit 2
};

/// Reads the environment through `getenv` (PORT, QP_HOST, QP_THREADS, QP_MAX_COMPUTE,
/// QP_SMALL_RESERVE, QP_SMALL_COST, QP_HEAVY_WAIT, QP_DEADLINE, QP_MAX_BODY_BYTES, QP_MAX_TOTAL,
/// QP_MAX_SIDES, QP_MAX_BATCH, QP_MAX_PATCHES, QP_MAX_QUADS, QP_CACHE_SIZE, QP_BATCH_THREADS,
/// QP_BATCH_BUDGET, QP_READ_TIMEOUT, QP_WRITE_TIMEOUT, QP_KEEP_ALIVE_TIMEOUT, QP_KEEP_ALIVE_MAX,
/// QP_STATIC_DIR, QP_CORS_ORIGINS, SPDLOG_LEVEL), then the flags in `args` (argv without the
/// program name). Flags win over the environment. Never exits.
ConfigOutcome parse_config(const std::vector<std::string>& args,
                           const std::function<const char*(const char*)>& getenv);

/// The --help text: every flag, its variable and its default.
std::string usage();

}  // namespace qp::server
