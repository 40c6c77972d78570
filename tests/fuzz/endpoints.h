#pragma once
// What the fuzz targets and their corpus replay test share: the endpoints by name, the API
// limits fuzzing runs under, and the checks every answer must pass.

#include <string>
#include <string_view>
#include <vector>

#include "qp/api/handlers.h"
#include "qp/api/router.h"

namespace qp::fuzz {

/// The endpoints that take a request body, by the name of their corpus folder.
const std::vector<std::string>& endpoint_names();

/// Calls the handler of `endpoint` (one of endpoint_names()) with `body`.
api::Response call_endpoint(std::string_view endpoint, std::string_view body,
                            const api::ApiConfig& config);

/// Production limits except a smaller total and batch, so that a fuzzer spends its time on
/// decoding rather than on large meshes; every limit path stays reachable.
api::ApiConfig fuzz_config();

/// Empty when `response` is a clean answer: a status we send on purpose (never 5xx), a JSON
/// body, an error body whose code is in the error table with that status, and for a
/// successful result a mesh of quads whose indices are in range. Otherwise what is wrong.
std::string check_response(std::string_view endpoint, const api::Response& response);

/// Reads fuzz bytes as a request for the router: line 1 method, line 2 path with an optional
/// ?query (split on & and =, not decoded), line 3 Content-Type, the rest the body (a view
/// into `bytes`).
api::HttpRequest decode_request(std::string_view bytes);

/// Empty when the router's answer to `request` is clean: never 5xx; errors and body-endpoint
/// results pass check_response; other JSON parses; a non-JSON answer is a 200 rendering or
/// an empty 204.
std::string check_dispatch(const api::HttpRequest& request, const api::Response& response);

/// The router the request fuzzer and its replay use (API routes under fuzz_config()).
const api::Router& fuzz_router();

}  // namespace qp::fuzz
