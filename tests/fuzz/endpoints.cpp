#include "endpoints.h"

#include <nlohmann/json.hpp>

#include "qp/api/errors.h"

namespace qp::fuzz {
namespace {

using nlohmann::json;

std::string check_mesh(const json& mesh) {
  if (!mesh.is_object()) return "result without a mesh object";
  const json& vertices = mesh.value("vertices", json());
  const json& faces = mesh.value("faces", json());
  if (!vertices.is_array() || !faces.is_array()) return "mesh without vertices or faces";
  for (const auto& v : vertices) {
    if (!v.is_array() || v.size() != 3) return "a vertex is not [x, y, z]";
  }
  const auto count = static_cast<long long>(vertices.size());
  for (const auto& f : faces) {
    if (!f.is_array() || f.size() != 4) return "a face is not a quad";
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
      } else if (auto bad = check_mesh(entry.value("mesh", json())); !bad.empty()) {
        return "batch entry: " + bad;
      }
    }
    return {};
  }
  return check_mesh(body.value("mesh", json()));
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

}  // namespace qp::fuzz
