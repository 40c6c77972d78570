#include "qp/api/router.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>

#include "qp/api/errors.h"
#include "qp/api/formats.h"
#include "request_params.h"

namespace qp::api {
namespace {

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

bool iequals(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i) {
    if (std::tolower(static_cast<unsigned char>(a[i])) !=
        std::tolower(static_cast<unsigned char>(b[i]))) {
      return false;
    }
  }
  return true;
}

// HEAD is answered by the GET route (the server drops the body).
std::string_view effective_method(std::string_view method) {
  return method == "HEAD" ? std::string_view("GET") : method;
}

// The `format` query parameter; nullopt (after filling `error`) when it is not one we know.
std::optional<Format> query_format(const HttpRequest& request, bool result_route, Response& error) {
  auto range = request.query.equal_range("format");
  std::string name;
  for (auto it = range.first; it != range.second; ++it) {
    if (!name.empty() && it->second != name) {
      error = error_response(ErrorCode::kInvalidField,
                             "format is given twice with different values", "format");
      return std::nullopt;
    }
    name = it->second;
  }
  auto format = parse_format(name);
  if (!format || (!result_route && *format != Format::kJson)) {
    error = error_response(ErrorCode::kInvalidField,
                           result_route ? "format must be json, obj or svg"
                                        : "this route answers JSON only (format=json)",
                           "format");
    return std::nullopt;
  }
  return format;
}

// One SAX pass over a request body that collects what admission and the batch budget need,
// without building a DOM (neither size nor nesting can hurt; anything odd stops the scan):
// the top-level "sides", "alternatives" and "deadline_ms", the number of points of a
// top-level "boundary.loop", and per entry of a top-level "requests" array its "sides" and
// "alternatives". Side values are capped at `cap` (larger
// ones fail on their own, too_large, and cost little), negative ones count 0 and floats are
// not counted (the handler rejects them).
struct ScannedPatch {
  long long sides = 0;  // number of entries in the sides array
  long long total = 0;  // their sum, capped at the cap
  bool alternatives = false;
  long long loop_points = 0;  // points of boundary.loop (the server chooses the corners)
};

class RequestScan : public nlohmann::json_sax<nlohmann::json> {
 public:
  RequestScan(long long cap, std::size_t max_depth) : cap_(cap), max_depth_(max_depth) {}

  ScannedPatch top;
  std::vector<ScannedPatch> entries;  // the "requests" array's objects and arrays, in order
  double deadline_ms = 0;
  long long patches = 0;  // entries of a top-level "patches" array (a network)

  bool null() override { return true; }
  bool boolean(bool v) override {
    if (v && depth_ == 1 && key_[1] == "alternatives") top.alternatives = true;
    if (v && depth_ == 3 && in_entry_ && key_[3] == "alternatives")
      entries.back().alternatives = true;
    return true;
  }
  bool number_integer(number_integer_t v) override {
    number(static_cast<double>(v));
    return add(v < 0 ? 0 : v);
  }
  bool number_unsigned(number_unsigned_t v) override {
    number(static_cast<double>(v));
    return add(v > static_cast<number_unsigned_t>(cap_) ? cap_ : static_cast<long long>(v));
  }
  bool number_float(number_float_t v, const string_t&) override {
    number(v);
    if (ScannedPatch* p = sides_target()) ++p->sides;
    return true;
  }
  bool string(string_t&) override {
    if (ScannedPatch* p = sides_target()) ++p->sides;
    return true;
  }
  bool binary(binary_t&) override { return true; }
  bool start_object(std::size_t) override {
    ++depth_;
    if (depth_ == 3 && in_patches_) ++patches;
    if (depth_ == 3 && in_requests_) {
      entries.emplace_back();
      in_entry_ = true;
    }
    return depth_ <= max_depth_;
  }
  bool end_object() override {
    if (depth_ == 3) in_entry_ = false;
    --depth_;
    return true;
  }
  bool key(string_t& k) override {
    if (depth_ < key_.size()) key_[depth_] = k;
    return true;
  }
  bool start_array(std::size_t) override {
    ++depth_;
    if (depth_ == 2 && key_[1] == "requests") in_requests_ = true;
    if (depth_ == 2 && key_[1] == "sides") in_top_sides_ = true;
    if (depth_ == 3 && key_[1] == "boundary" && key_[2] == "loop") in_top_loop_ = true;
    if (depth_ == 4 && in_top_loop_) top.loop_points = std::min(cap_, top.loop_points + 1);
    if (depth_ == 2 && key_[1] == "patches") in_patches_ = true;
    if (depth_ == 3 && in_patches_) ++patches;
    if (depth_ == 3 && in_requests_) entries.emplace_back();  // an entry that is no object
    if (depth_ == 4 && in_entry_ && key_[3] == "sides") in_entry_sides_ = true;
    return depth_ <= max_depth_;
  }
  bool end_array() override {
    if (depth_ == 4) in_entry_sides_ = false;
    if (depth_ == 3) in_top_loop_ = false;
    if (depth_ == 2) in_requests_ = in_top_sides_ = in_patches_ = false;
    --depth_;
    return true;
  }
  bool parse_error(std::size_t, const std::string&, const nlohmann::detail::exception&) override {
    return false;
  }

 private:
  // The patch whose sides array holds the value being read now, if any.
  ScannedPatch* sides_target() {
    if (depth_ == 2 && in_top_sides_) return &top;
    if (depth_ == 4 && in_entry_sides_) return &entries.back();
    return nullptr;
  }
  void number(double v) {
    if (depth_ == 1 && key_[1] == "deadline_ms" && std::isfinite(v) && v > 0) deadline_ms = v;
  }
  bool add(long long v) {
    if (ScannedPatch* p = sides_target()) {
      ++p->sides;
      p->total = std::min(cap_, p->total + std::min(v, cap_));
    }
    return true;
  }
  long long cap_;
  std::size_t max_depth_;
  std::size_t depth_ = 0;
  std::array<std::string, 4> key_;  // the last key read at depths 1..3
  bool in_requests_ = false, in_entry_ = false, in_top_sides_ = false, in_entry_sides_ = false,
       in_top_loop_ = false;
  bool in_patches_ = false;
};

// Faces a patch of `n` sides and `total` edges is expected to have (fitted on the catalogue's
// defaults and the decompositions: within about 30 % from 4 to 16 sides).
double expected_faces(long long n, long long total) {
  if (n < 2 || total <= 0) return 0;
  const double k = n >= 7 ? 0.25 : 0.19;
  return k * static_cast<double>(total) * static_cast<double>(total) /
         std::pow(static_cast<double>(n), 0.8);
}

// Work of one patch in microseconds (RequestCost): selection plus positions and output for one
// pattern; the search plus a merged mesh for a decomposition (measured 3-5 us and 8-19 us a
// face on this project's machine, the search about 10 ms).
double patch_work(const ScannedPatch& p, int max_sides) {
  if (p.loop_points > 0) {
    // The corner search: about 32 topologies and 6 fills of a four-sided patch of the loop.
    const double faces = expected_faces(4, p.loop_points);
    double work = 32 * 30 + 6 * (30 + 3 * faces);
    if (p.alternatives) work *= 2;
    return work;
  }
  const long long n = std::min<long long>(p.sides, max_sides);
  const double faces = expected_faces(n, p.total);
  double work = n >= 7 ? 10'000 + 12 * faces : 30 + 3 * faces;
  if (p.alternatives) work *= 2;
  return work;
}

}  // namespace

double batch_cost(std::string_view body, long long max_total, std::size_t max_depth) {
  if (max_total <= 0) return 0;
  // Entries over the cap fail on their own (too_large) and cost little: count them at the cap.
  RequestScan scan(max_total, max_depth);
  if (!nlohmann::json::sax_parse(body.begin(), body.end(), &scan)) return 0;
  long double cost = 0;
  for (const auto& e : scan.entries) cost += static_cast<long double>(e.total) * e.total;
  const long double unit = static_cast<long double>(max_total) * max_total;
  return static_cast<double>(cost / unit);
}

RequestCost request_cost(std::string_view path, std::string_view body, const ApiConfig& config) {
  RequestCost out;
  out.work_us = 30;
  RequestScan scan(config.limits.max_total, config.max_depth);
  const bool many = path == "/v1/batch" || path == "/v1/network";
  // A body of only {"sides": [...]} scans as its side counts (each at least 0, at most the
  // cap, the total capped too); any other is scanned.
  if (auto sides = many ? std::nullopt : detail::plain_sides_body(body, config)) {
    const long long cap = config.limits.max_total;
    for (const int v : *sides) {
      ++scan.top.sides;
      scan.top.total = std::min(cap, scan.top.total + std::min<long long>(std::max(v, 0), cap));
    }
  } else if (!nlohmann::json::sax_parse(body.begin(), body.end(), &scan)) {
    return out;
  }
  out.deadline_ms = scan.deadline_ms;
  const int max_sides = config.limits.max_sides;
  if (path == "/v1/batch") {
    double work = 0;
    for (const auto& e : scan.entries) work += patch_work(e, max_sides);
    out.work_us = std::max(out.work_us, work);
    const auto n = static_cast<unsigned>(std::min<std::size_t>(scan.entries.size(), 1u << 16));
    out.threads = std::max(1u, std::min(config.batch_threads, n));
    return out;
  }
  if (path == "/v1/network") {
    // About 40 us a patch of the sizes networks have (counts, fill, weld, JSON), on as many
    // threads as a batch.
    out.work_us = std::max(out.work_us, 40.0 * static_cast<double>(scan.patches));
    out.threads = std::max(
        1u, std::min<unsigned>(config.batch_threads,
                               static_cast<unsigned>(std::min<long long>(scan.patches, 1 << 16))));
    return out;
  }
  ScannedPatch top = scan.top;
  if (path == "/v1/alternatives") top.alternatives = false;  // the list is all it computes
  out.work_us = std::max(out.work_us, patch_work(top, max_sides));
  const long long n = std::min<long long>(top.sides, max_sides);
  const double faces =
      top.loop_points > 0 ? expected_faces(4, top.loop_points) : expected_faces(n, top.total);
  if (path != "/v1/alternatives" && faces >= 2048) out.threads = 2;
  return out;
}

std::string limits_json(const ApiConfig& config, const RouteLimits& limits) {
  nlohmann::ordered_json j = {{"max_sides", config.limits.max_sides},
                              {"max_total", config.limits.max_total},
                              {"max_batch", config.max_batch},
                              {"batch_budget", limits.batch_budget},
                              {"max_patches", config.max_patches},
                              {"max_quads", config.max_quads},
                              {"max_body_bytes", limits.max_body_bytes},
                              {"max_network_body_bytes", limits.max_network_body_bytes},
                              {"deadline_seconds", limits.deadline_seconds}};
  return dump(j);
}

bool is_json_media_type(std::string_view content_type) {
  std::string_view type = trim(content_type.substr(0, content_type.find(';')));
  if (iequals(type, "application/json")) return true;
  constexpr std::string_view kPrefix = "application/";
  constexpr std::string_view kSuffix = "+json";
  return type.size() > kPrefix.size() + kSuffix.size() &&
         iequals(type.substr(0, kPrefix.size()), kPrefix) &&
         iequals(type.substr(type.size() - kSuffix.size()), kSuffix);
}

void Router::add(std::string method, std::string path, RouteHandler handler, bool json_body) {
  for (auto& r : routes_) {
    if (r.method == method && r.path == path) {
      r.handler = std::move(handler);
      r.json_body = json_body;
      return;
    }
  }
  routes_.push_back({std::move(method), std::move(path), std::move(handler), json_body});
}

void Router::set_fallback(RouteHandler handler) { fallback_ = std::move(handler); }

std::vector<std::string> Router::allowed_methods(std::string_view path) const {
  std::vector<std::string> methods;
  for (const auto& r : routes_) {
    if (r.path == path) {
      methods.push_back(r.method);
      if (r.method == "GET") methods.push_back("HEAD");
    }
  }
  if (!methods.empty()) methods.push_back("OPTIONS");
  return methods;
}

std::string Router::label(std::string_view method, std::string_view path) const {
  const std::string_view m = effective_method(method);
  for (const auto& r : routes_) {
    if (r.path == path && (r.method == m || m == "OPTIONS")) return r.path;
  }
  if (fallback_ && m == "GET") return "static";
  return "unmatched";
}

std::optional<Response> Router::precheck(const HttpRequest& request) const {
  const std::string_view method = effective_method(request.method);
  bool path_known = false;
  for (const auto& r : routes_) {
    if (r.path != request.path) continue;
    path_known = true;
    if (r.method != method) continue;
    if (r.json_body && !is_json_media_type(request.content_type)) {
      return error_response(
          ErrorCode::kUnsupportedMediaType,
          request.content_type.empty()
              ? "send the body with Content-Type: application/json"
              : "Content-Type " + request.content_type + " is not supported; send application/json",
          "Content-Type");
    }
    return std::nullopt;
  }
  if (path_known) {
    if (method == "OPTIONS") {
      Response r;
      r.status = 204;
      r.content_type.clear();
      return r;
    }
    std::string allowed;
    for (const auto& m : allowed_methods(request.path))
      allowed += (allowed.empty() ? "" : ", ") + m;
    return error_response(
        ErrorCode::kMethodNotAllowed,
        request.method + " is not allowed on " + request.path + " (allowed: " + allowed + ")");
  }
  if (fallback_ && method == "GET") return std::nullopt;
  return error_response(ErrorCode::kNotFound, "no route " + request.path);
}

Response Router::dispatch(const HttpRequest& request) const {
  if (auto answer = precheck(request)) return std::move(*answer);
  const std::string_view method = effective_method(request.method);
  for (const auto& r : routes_) {
    if (r.path == request.path && r.method == method) return r.handler(request);
  }
  return fallback_(request);  // precheck passed without a route: a GET with a fallback
}

Router make_api_router(const ApiConfig& config, const RouteLimits& limits) {
  Router router;
  // Result routes accept ?format=json|obj|svg.
  using ResultHandler =
      Response (*)(std::string_view, const ApiConfig&, Format, const RequestContext&);
  auto result_route = [&router, config](const char* path, ResultHandler handler) {
    router.add(
        "POST", path,
        [config, handler](const HttpRequest& request) {
          Response error;
          auto format = query_format(request, true, error);
          if (!format) return error;
          return handler(request.body, config, *format, request.context);
        },
        true);
  };
  result_route("/v1/quadrangulate", &handle_quadrangulate);
  result_route("/v1/adjust", &handle_adjust);
  result_route("/v1/transfer", &handle_transfer);

  using JsonHandler = Response (*)(std::string_view, const ApiConfig&, const RequestContext&);
  auto json_route = [&router, config](const char* path, JsonHandler handler) {
    router.add(
        "POST", path,
        [config, handler](const HttpRequest& request) {
          Response error;
          if (!query_format(request, false, error)) return error;
          return handler(request.body, config, request.context);
        },
        true);
  };
  json_route("/v1/alternatives", &handle_alternatives);
  router.add(
      "POST", "/v1/network",
      [config](const HttpRequest& request) {
        Response error;
        auto format = query_format(request, true, error);
        if (!format) return error;
        return handle_network(request.body, config, *format, request.context);
      },
      true);
  router.add(
      "POST", "/v1/batch",
      [config, limits](const HttpRequest& request) {
        Response error;
        if (!query_format(request, false, error)) return error;
        const double cost = batch_cost(request.body, config.limits.max_total, config.max_depth);
        if (cost > limits.batch_budget) {
          char text[200];
          std::snprintf(text, sizeof text,
                        "this batch costs about %.1f of the largest single request (%lld edges); "
                        "the limit is %g: split it",
                        cost, config.limits.max_total, limits.batch_budget);
          return error_response(ErrorCode::kTooLarge, text, "requests");
        }
        return handle_batch(request.body, config, request.context);
      },
      true);

  router.add("GET", "/v1/patterns", [](const HttpRequest& request) {
    Response error;
    if (!query_format(request, false, error)) return error;
    return handle_patterns();
  });
  // Both answers are fixed for the life of the router: built once.
  const std::string limits_body = limits_json(config, limits);
  router.add("GET", "/v1/limits", [limits_body](const HttpRequest& request) {
    Response error;
    if (!query_format(request, false, error)) return error;
    Response r;
    r.body = limits_body;
    return r;
  });
  router.add("GET", "/healthz",
             [health = R"({"status":"ok","limits":)" + limits_body + "}"](const HttpRequest&) {
               Response r;
               r.body = health;
               return r;
             });
  auto document = std::make_shared<const std::string>(openapi_document(config, limits));
  router.add("GET", "/openapi.json", [document](const HttpRequest&) {
    Response r;
    r.body = *document;
    return r;
  });
  return router;
}

}  // namespace qp::api
