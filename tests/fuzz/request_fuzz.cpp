// libFuzzer target for the request layer: the input is read as a request for the API router
// (line 1 method, line 2 path with an optional ?query, line 3 Content-Type, the rest the
// body) and dispatched. Every answer must be a deliberate status (never 5xx); JSON answers
// must pass check_response, which knows the error table.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

#include "endpoints.h"
#include "qp/api/router.h"

namespace {

std::string_view next_line(std::string_view& rest) {
  const size_t end = rest.find('\n');
  std::string_view line = rest.substr(0, end);
  rest = end == std::string_view::npos ? std::string_view() : rest.substr(end + 1);
  return line;
}

// The endpoint name check_response expects for a path, "" when it is not a body endpoint.
std::string endpoint_of(std::string_view path) {
  constexpr std::string_view kPrefix = "/v1/";
  if (path.substr(0, kPrefix.size()) != kPrefix) return {};
  const std::string name(path.substr(kPrefix.size()));
  for (const auto& e : qp::fuzz::endpoint_names()) {
    if (e == name) return name;
  }
  return {};
}

[[noreturn]] void fail(const char* what, const qp::api::Response& r) {
  std::fprintf(stderr, "bad answer: %s\nstatus %d type %s body %.500s\n", what, r.status,
               r.content_type.c_str(), r.body.c_str());
  std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const qp::api::Router router = qp::api::make_api_router(qp::fuzz::fuzz_config());
  std::string_view rest(reinterpret_cast<const char*>(data), size);
  qp::api::HttpRequest request;
  request.method = std::string(next_line(rest));
  std::string_view target = next_line(rest);
  request.content_type = std::string(next_line(rest));
  request.body = rest;
  const size_t q = target.find('?');
  request.path = std::string(target.substr(0, q));
  if (q != std::string_view::npos) {
    std::string_view query = target.substr(q + 1);
    while (!query.empty()) {
      const size_t amp = query.find('&');
      std::string_view item = query.substr(0, amp);
      const size_t eq = item.find('=');
      request.query.emplace(std::string(item.substr(0, eq)),
                            eq == std::string_view::npos ? "" : std::string(item.substr(eq + 1)));
      query = amp == std::string_view::npos ? std::string_view() : query.substr(amp + 1);
    }
  }
  const qp::api::Response response = router.dispatch(request);
  if (response.status >= 500 || response.status < 200) fail("status", response);
  const bool json = response.content_type.rfind("application/json", 0) == 0;
  if (!json && response.status != 200) fail("an error that is not JSON", response);
  if (json) {
    // Errors and body-endpoint results get the full checks; other JSON (patterns, health,
    // the OpenAPI document) must at least parse.
    const std::string endpoint = endpoint_of(request.path);
    if (response.status >= 400 || !endpoint.empty()) {
      const std::string problem =
          qp::fuzz::check_response(endpoint.empty() ? "quadrangulate" : endpoint, response);
      if (!problem.empty()) fail(problem.c_str(), response);
    } else if (response.status != 204 && !nlohmann::json::accept(response.body)) {
      fail("a body that is not JSON", response);
    }
  }
  return 0;
}
