#include "qp/api/router.h"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "qp/api/errors.h"
#include "qp/api/formats.h"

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

// SAX pass over {"requests": [{"sides": [...]}, ...]} summing (edge total)^2 per entry. A
// DOM is not built, so neither size nor nesting can hurt; anything odd stops the scan.
class BatchCostScan : public nlohmann::json_sax<nlohmann::json> {
 public:
  BatchCostScan(long long cap, std::size_t max_depth) : cap_(cap), max_depth_(max_depth) {}
  long double cost() const { return cost_; }

  bool null() override { return true; }
  bool boolean(bool) override { return true; }
  bool number_integer(number_integer_t v) override { return add(v < 0 ? 0 : v); }
  bool number_unsigned(number_unsigned_t v) override {
    return add(v > static_cast<number_unsigned_t>(cap_) ? cap_ : static_cast<long long>(v));
  }
  bool number_float(number_float_t, const string_t&) override { return true; }
  bool string(string_t&) override { return true; }
  bool binary(binary_t&) override { return true; }
  bool start_object(std::size_t) override { return ++depth_ <= max_depth_; }
  bool end_object() override {
    --depth_;
    return true;
  }
  bool key(string_t& k) override {
    if (depth_ == 1) top_key_ = k;
    if (depth_ == 3) entry_key_ = k;
    return true;
  }
  bool start_array(std::size_t) override {
    ++depth_;
    if (depth_ == 2 && top_key_ == "requests") in_requests_ = true;
    if (depth_ == 4 && in_requests_ && entry_key_ == "sides") {
      in_sides_ = true;
      total_ = 0;
    }
    return depth_ <= max_depth_;
  }
  bool end_array() override {
    if (depth_ == 4 && in_sides_) {
      cost_ += static_cast<long double>(total_) * static_cast<long double>(total_);
      in_sides_ = false;
    }
    if (depth_ == 2) in_requests_ = false;
    --depth_;
    return true;
  }
  bool parse_error(std::size_t, const std::string&, const nlohmann::detail::exception&) override {
    return false;
  }

 private:
  bool add(long long v) {
    if (in_sides_ && depth_ == 4) total_ = std::min(cap_, total_ + std::min(v, cap_));
    return true;
  }
  long long cap_;
  std::size_t max_depth_;
  std::size_t depth_ = 0;
  std::string top_key_, entry_key_;
  bool in_requests_ = false, in_sides_ = false;
  long long total_ = 0;
  long double cost_ = 0;
};

}  // namespace

double batch_cost(std::string_view body, long long max_total, std::size_t max_depth) {
  if (max_total <= 0) return 0;
  // Entries over the cap fail on their own (too_large) and cost little: count them at the cap.
  BatchCostScan scan(max_total, max_depth);
  if (!nlohmann::json::sax_parse(body.begin(), body.end(), &scan)) return 0;
  const long double unit = static_cast<long double>(max_total) * max_total;
  return static_cast<double>(scan.cost() / unit);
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

Response Router::dispatch(const HttpRequest& request) const {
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
    return r.handler(request);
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
  if (fallback_ && method == "GET") return fallback_(request);
  return error_response(ErrorCode::kNotFound, "no route " + request.path);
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
  router.add("GET", "/healthz", [](const HttpRequest&) {
    Response r;
    r.body = R"({"status":"ok"})";
    return r;
  });
  router.add("GET", "/openapi.json", [](const HttpRequest&) {
    Response r;
    r.body = openapi_document();
    return r;
  });
  return router;
}

}  // namespace qp::api
