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
  /// Requests computing at once (/v1/* POSTs); the others wait. Bounds CPU and memory (a
  /// request of 2000 edges peaks near 200 MB) independently of the connection count.
  unsigned max_compute = 4;
  std::size_t max_body_bytes = 1 << 20;
  std::chrono::milliseconds read_timeout{5000};
  std::chrono::milliseconds write_timeout{5000};
  std::chrono::milliseconds keep_alive_timeout{5000};
  std::size_t keep_alive_max = 100;       ///< requests on one connection before it is closed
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
/// QP_MAX_BODY_BYTES, QP_MAX_TOTAL, QP_MAX_SIDES, QP_MAX_BATCH, QP_BATCH_THREADS, QP_READ_TIMEOUT,
/// QP_BATCH_BUDGET, QP_WRITE_TIMEOUT, QP_STATIC_DIR, QP_CORS_ORIGINS, SPDLOG_LEVEL), then the flags
/// in `args` (argv without the program name). Flags win over the environment. Never exits.
ConfigOutcome parse_config(const std::vector<std::string>& args,
                           const std::function<const char*(const char*)>& getenv);

/// The --help text: every flag, its variable and its default.
std::string usage();

}  // namespace qp::server
