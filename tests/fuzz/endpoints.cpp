#include "endpoints.h"

#include <nlohmann/json.hpp>

#include "qp/api/errors.h"

namespace qp::fuzz {
namespace {

using nlohmann::json;

// The mesh of a result: faces are quads, except that an odd-loop fill ("odd": "triangle") has
// exactly one triangle, the face its "triangles" names.
std::string check_mesh(const json& result) {
  const json& mesh = result.value("mesh", json());
  if (!mesh.is_object()) return "result without a mesh object";
  const json& vertices = mesh.value("vertices", json());
  const json& faces = mesh.value("faces", json());
  if (!vertices.is_array() || !faces.is_array()) return "mesh without vertices or faces";
  for (const auto& v : vertices) {
    if (!v.is_array() || v.size() != 3) return "a vertex is not [x, y, z]";
  }
  const auto count = static_cast<long long>(vertices.size());
  const json& triangles = result.value("triangles", json::array());
  if (!triangles.is_array() || triangles.size() > 1) return "more than one triangle";
  for (size_t i = 0; i < faces.size(); ++i) {
    const json& f = faces[i];
    const bool listed = !triangles.empty() && triangles[0].is_number_integer() &&
                        triangles[0].get<long long>() == static_cast<long long>(i);
    if (!f.is_array() || f.size() != (listed ? 3u : 4u))
      return listed ? "the listed triangle is not a triangle" : "a face is not a quad";
    for (const auto& index : f) {
      if (!index.is_number_integer() || index.get<long long>() < 0 ||
          index.get<long long>() >= count) {
        return "a face index is out of range";
      }
    }
  }
  return {};
}

// A successful body of `endpoint`; batch entries are checked as quadrangulate results.
std::string check_success(std::string_view endpoint, const json& body) {
  if (endpoint == "alternatives") {
    return body.contains("alternatives") && body["alternatives"].is_array()
               ? ""
               : "no alternatives array";
  }
  if (endpoint == "batch") {
    if (!body.contains("results") || !body["results"].is_array()) return "no results array";
    for (const auto& entry : body["results"]) {
      if (!entry.is_object()) return "a batch entry is not an object";
      if (entry.contains("error")) {
        const json& e = entry["error"];
        if (!e.is_object() || !e.contains("code") || !e["code"].is_string())
          return "a batch error has no code";
        auto code = api::error_from_name(e["code"].get<std::string>());
        if (!code) return "a batch error code is not in the table";
        if (*code == ErrorCode::kInternal) return "a batch entry hit the internal error";
      } else if (auto bad = check_mesh(entry); !bad.empty()) {
        return "batch entry: " + bad;
      }
    }
    return {};
  }
  return check_mesh(body);
}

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
  for (const auto& e : endpoint_names()) {
    if (e == name) return name;
  }
  return {};
}

}  // namespace

const std::vector<std::string>& endpoint_names() {
  static const std::vector<std::string> names = {"quadrangulate", "alternatives", "adjust",
                                                 "transfer", "batch"};
  return names;
}

api::Response call_endpoint(std::string_view endpoint, std::string_view body,
                            const api::ApiConfig& config) {
  if (endpoint == "quadrangulate") return api::handle_quadrangulate(body, config);
  if (endpoint == "alternatives") return api::handle_alternatives(body, config);
  if (endpoint == "adjust") return api::handle_adjust(body, config);
  if (endpoint == "transfer") return api::handle_transfer(body, config);
  if (endpoint == "batch") return api::handle_batch(body, config);
  return api::error_response(ErrorCode::kNotFound, "no endpoint " + std::string(endpoint));
}

api::ApiConfig fuzz_config() {
  api::ApiConfig config;
  config.limits.max_total = 120;
  config.max_batch = 4;
  return config;
}

std::string check_response(std::string_view endpoint, const api::Response& response) {
  if (response.status >= 500) return "status " + std::to_string(response.status);
  if (response.content_type != "application/json") return "content type " + response.content_type;
  const json body = json::parse(response.body, nullptr, false);
  if (body.is_discarded() || !body.is_object()) return "the body is not a JSON object";
  if (response.status == 200) return check_success(endpoint, body);
  if (response.status < 400) return "status " + std::to_string(response.status);
  if (!body.contains("error") || !body["error"].is_object())
    return "an error status without an error object";
  const json& e = body["error"];
  if (!e.contains("code") || !e["code"].is_string() || !e.contains("message") ||
      !e["message"].is_string()) {
    return "an error without code and message";
  }
  auto code = api::error_from_name(e["code"].get<std::string>());
  if (!code) return "unknown error code " + e["code"].get<std::string>();
  if (api::error_info(*code).http_status != response.status) {
    return "code " + e["code"].get<std::string>() + " sent with status " +
           std::to_string(response.status);
  }
  return {};
}

api::HttpRequest decode_request(std::string_view bytes) {
  std::string_view rest = bytes;
  api::HttpRequest request;
  request.method = std::string(next_line(rest));
  std::string_view target = next_line(rest);
  request.content_type = std::string(next_line(rest));
  request.body = rest;
  const size_t q = target.find('?');
  request.path = std::string(target.substr(0, q));
  if (q == std::string_view::npos) return request;
  std::string_view query = target.substr(q + 1);
  while (!query.empty()) {
    const size_t amp = query.find('&');
    std::string_view item = query.substr(0, amp);
    const size_t eq = item.find('=');
    request.query.emplace(std::string(item.substr(0, eq)),
                          eq == std::string_view::npos ? "" : std::string(item.substr(eq + 1)));
    query = amp == std::string_view::npos ? std::string_view() : query.substr(amp + 1);
  }
  return request;
}

std::string check_dispatch(const api::HttpRequest& request, const api::Response& response) {
  if (response.status >= 500 || response.status < 200)
    return "status " + std::to_string(response.status);
  if (response.status == 204) return response.body.empty() ? "" : "a 204 with a body";
  const bool is_json = response.content_type.rfind("application/json", 0) == 0;
  if (!is_json) return response.status == 200 ? "" : "an error that is not JSON";
  const std::string endpoint = endpoint_of(request.path);
  if (response.status >= 400 || !endpoint.empty()) {
    return check_response(endpoint.empty() ? "quadrangulate" : endpoint, response);
  }
  if (!json::accept(response.body)) return "a body that is not JSON";
  return {};
}

const api::Router& fuzz_router() {
  static const api::Router router = api::make_api_router(fuzz_config());
  return router;
}

}  // namespace qp::fuzz
