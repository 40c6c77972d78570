#pragma once
// The HTTP route table, without sockets: a request as plain values in, a Response out.
// The server adapts cpp-httplib to this; tests drive it directly. Routing decides 404, 405
// and 415 here so that every transport answers them the same way.

#include <functional>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "qp/api/handlers.h"

namespace qp::api {

/// A request as the router sees it.
struct HttpRequest {
  std::string method;                             ///< "GET", "POST", ...
  std::string path;                               ///< decoded path, no query
  std::multimap<std::string, std::string> query;  ///< decoded query parameters
  std::string content_type;                       ///< the Content-Type header, may be empty
  std::string_view body;
  RequestContext context;  ///< arrival time and the transport's deadline
};

using RouteHandler = std::function<Response(const HttpRequest&)>;

/// One route: exact path and method.
struct Route {
  std::string method;
  std::string path;
  RouteHandler handler;
  bool json_body = false;  ///< POST routes that take a JSON body (415 otherwise)
};

/// Exact-path routing with 404/405/415 answered as JSON errors.
class Router {
 public:
  /// Adds a route; a later route with the same method and path replaces the earlier one.
  void add(std::string method, std::string path, RouteHandler handler, bool json_body = false);
  /// Answers GET/HEAD requests whose path matches no route (e.g. static files). Without one,
  /// such requests get 404 not_found.
  void set_fallback(RouteHandler handler);

  /// Routes a request. Errors: not_found (404), method_not_allowed (405),
  /// unsupported_media_type (415) for a JSON route whose Content-Type is not JSON, and
  /// invalid_field (400, field "format") for an unknown `format` query parameter; everything
  /// else comes from the handler.
  Response dispatch(const HttpRequest& request) const;
  /// The answer dispatch() gives without looking at the body or calling a handler: 404, 405,
  /// 415, or the 204 of a preflight OPTIONS; nullopt when a handler (or the fallback) decides.
  /// Lets the server answer these before it reads (or waits for compute for) a body.
  std::optional<Response> precheck(const HttpRequest& request) const;

  /// The methods a path answers (empty when the path has no route), e.g. {"GET", "POST"}.
  std::vector<std::string> allowed_methods(std::string_view path) const;
  /// The bounded label for metrics: the route path, "static" for the fallback, "unmatched".
  std::string label(std::string_view method, std::string_view path) const;
  const std::vector<Route>& routes() const { return routes_; }

 private:
  std::vector<Route> routes_;
  RouteHandler fallback_;
};

/// True for `application/json` and `application/<x>+json`, with any parameters.
bool is_json_media_type(std::string_view content_type);

/// Limits the routes add on top of the handlers', and the server's own that GET /v1/limits
/// (and /healthz) report.
struct RouteLimits {
  /// A batch may cost at most this many of the largest single requests, the cost of a
  /// request counted as the square of its edge total (mesh size grows with it). Else 413
  /// too_large. Keeps one batch from taking the machine for minutes.
  double batch_budget = 4;
  std::size_t max_body_bytes = 1 << 20;           ///< reported only: the server enforces it
  std::size_t max_network_body_bytes = 32 << 20;  ///< the same for POST /v1/network
  double deadline_seconds = 10;                   ///< reported only: the server enforces it
};

/// The cost of a /v1/batch body in units of one request of `max_total` edges (see
/// RouteLimits). Scans without building a DOM; 0 when the body does not parse (the handler
/// reports that).
double batch_cost(std::string_view body, long long max_total, std::size_t max_depth);

/// What admission control knows about a compute request before running it.
struct RequestCost {
  /// Expected work on one core, in microseconds of this project's reference machine: a rough
  /// model of the edge total and side count (see request_cost), good for telling a 30 us
  /// patch from a one-second one, not for scheduling to the millisecond.
  double work_us = 0;
  /// Threads the request would use at once: a batch's workers, two for a positions solve
  /// large enough to be split (qp::Context::threads), else one.
  unsigned threads = 1;
  /// The body's top-level `deadline_ms` when it is a positive finite number, else 0 (the
  /// handler validates the field; this is only the scan the server needs before admission).
  double deadline_ms = 0;
};

/// Estimates the cost of a POST body for the route `path` without building a DOM: per patch
/// (N sides, edge total T) about F = k T^2 / N^0.8 faces (k 0.19 up to six sides, 0.25 above),
/// work 30 + 3 F us for one pattern, 10,000 + 12 F us for a decomposition (N >= 7), doubled
/// with "alternatives": true; a batch is the sum of its entries. A body that does not scan
/// costs the minimum (the handler answers it at once).
RequestCost request_cost(std::string_view path, std::string_view body, const ApiConfig& config);

/// The limits object of GET /v1/limits and of /healthz's "limits": max_sides, max_total,
/// max_batch, batch_budget, max_patches, max_quads, max_body_bytes, max_network_body_bytes,
/// deadline_seconds.
std::string limits_json(const ApiConfig& config, const RouteLimits& limits);

/// The API routes: /v1/* (with `?format=json|obj|svg` on result routes), /v1/limits,
/// /healthz and /openapi.json. The server adds /metrics and the static fallback.
Router make_api_router(const ApiConfig& config, const RouteLimits& limits = {});

/// The OpenAPI 3 document of every route the server answers, as JSON text, with the limits
/// of this configuration (e.g. the most sides) in its schemas.
std::string openapi_document(const ApiConfig& config, const RouteLimits& limits);
/// The same for the default configuration.
const std::string& openapi_document();

}  // namespace qp::api
