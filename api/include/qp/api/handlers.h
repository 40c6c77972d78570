#pragma once
// Request handlers: body in -> {status, body} out. No sockets, no HTTP library; the server
// and the CLI both call these.

#include <cstddef>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "qp/api/worker_pool.h"
#include "qp/core/deadline.h"
#include "qp/core/network/network.h"
#include "qp/core/result.h"
#include "qp/core/select/selection_cache.h"
#include "qp/core/types.h"

namespace qp::api {

/// What a handler answers.
struct Response {
  int status = 200;
  std::string body;
  std::string content_type = "application/json";
};

/// Output formats of a result.
enum class Format { kJson, kObj, kSvg };

/// Parses `json`, `obj` or `svg` (empty = json); nullopt otherwise.
std::optional<Format> parse_format(std::string_view name);

/// Limits of the API layer.
struct ApiConfig {
  Limits limits;
  std::size_t max_batch = 1000;     ///< requests in one /v1/batch
  unsigned batch_threads = 2;       ///< most threads computing one batch (its own + helpers)
  std::size_t max_depth = 32;       ///< JSON nesting depth
  int max_patches = 20000;          ///< patches in one /v1/network
  long long max_quads = 2'000'000;  ///< quads one /v1/network may build (estimated up front)
  /// Default selections shared by every copy of this config (bounded LRU, thread-safe);
  /// nullptr, or a capacity of 0, turns caching off. Its stats() feed the server's metrics.
  std::shared_ptr<SelectionCache> selection_cache = std::make_shared<SelectionCache>();
  /// Helper threads shared by every batch of every copy of this config (a batch runs on its
  /// caller's thread plus up to batch_threads - 1 of these); nullptr = batches run on their
  /// caller's thread alone. The server sizes it from --batch-threads.
  std::shared_ptr<WorkerPool> workers = std::make_shared<WorkerPool>(1);
};

/// What the transport knows about one request beyond its body.
struct RequestContext {
  /// When the request arrived; a body's `deadline_ms` counts from here.
  Deadline::Clock::time_point received = Deadline::Clock::now();
  /// The server's own deadline for this request (default: none). A body's `deadline_ms` may
  /// only shorten it.
  Deadline deadline;
  /// Cores the server's admission granted this request: the most threads it may run (a
  /// batch's workers, a positions solve on two threads). 0 = not counted: up to
  /// batch_threads for a batch, two for a solve.
  unsigned cores = 0;
};

/// POST /v1/quadrangulate. Errors: every code of the core and of request decoding, and
/// deadline_exceeded (503) once the request's deadline has passed.
Response handle_quadrangulate(std::string_view body, const ApiConfig& config,
                              Format format = Format::kJson, const RequestContext& context = {});
/// POST /v1/alternatives: {"sides"} -> {"sides", "alternatives"}.
Response handle_alternatives(std::string_view body, const ApiConfig& config,
                             const RequestContext& context = {});
/// POST /v1/adjust: {"sides", "pattern", "variable", "direction"} -> result body.
Response handle_adjust(std::string_view body, const ApiConfig& config,
                       Format format = Format::kJson, const RequestContext& context = {});
/// POST /v1/transfer: {"sides", "pattern", "from", "to"} -> result body.
Response handle_transfer(std::string_view body, const ApiConfig& config,
                         Format format = Format::kJson, const RequestContext& context = {});
/// POST /v1/batch: {"requests": [...]} -> {"results": [...]}, order kept, computed in parallel.
/// An entry that runs past the deadline is a deadline_exceeded error in its place.
Response handle_batch(std::string_view body, const ApiConfig& config,
                      const RequestContext& context = {});
/// POST /v1/network: {"vertices", "patches", "edge_length", ...} -> one welded quad mesh with
/// the counts of every curve (docs/network.md); ?format=obj for the mesh alone. The patches
/// are filled on up to batch_threads threads (the granted cores). Errors: invalid_field,
/// unsupported_sides, too_large, counts_infeasible, a patch's own errors (field
/// "patches[i]..."), deadline_exceeded.
Response handle_network(std::string_view body, const ApiConfig& config,
                        Format format = Format::kJson, const RequestContext& context = {});
/// The same for a request already decoded (the command line reads cage files into one).
Response solve_network_request(NetworkRequest request, const ApiConfig& config, Format format,
                               const RequestContext& context,
                               std::optional<long long> deadline_ms = std::nullopt);
/// GET /v1/patterns: the catalogue summary.
Response handle_patterns();

/// A response carrying `error` with the status of its code.
Response error_response(ErrorCode code, std::string message, std::string field = {});

}  // namespace qp::api
