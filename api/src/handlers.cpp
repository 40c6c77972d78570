// Request decoding and the handlers. Parsing never throws at the edge: json::parse runs with
// exceptions off, and every field is read through checked accessors that turn a wrong type or
// value into a typed Error naming the field.
#include "qp/api/handlers.h"

#include <algorithm>
#include <atomic>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <thread>

#include "qp/api/errors.h"
#include "qp/api/formats.h"
#include "qp/core/catalogue.h"
#include "qp/core/decompose.h"
#include "qp/core/explore.h"
#include "qp/core/quadrangulate.h"
#include "qp/core/select_pattern.h"

namespace qp::api {
namespace {

using nlohmann::json;
using ojson = nlohmann::ordered_json;  // output keeps field order

Error field_error(const std::string& field, const std::string& what) {
  return make_error(ErrorCode::kInvalidField, field + " " + what, field);
}

// Deepest nesting of arrays/objects, scanning outside strings. Lets us refuse absurd nesting
// before the parser builds anything.
std::size_t nesting_depth(std::string_view text) {
  std::size_t depth = 0, deepest = 0;
  bool in_string = false, escaped = false;
  for (char c : text) {
    if (in_string) {
      if (escaped) {
        escaped = false;
      } else if (c == '\\') {
        escaped = true;
      } else if (c == '"') {
        in_string = false;
      }
    } else if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      deepest = std::max(deepest, ++depth);
    } else if ((c == ']' || c == '}') && depth > 0) {
      --depth;
    }
  }
  return deepest;
}

Result<json> parse_body(std::string_view body, const ApiConfig& config) {
  if (body.find_first_not_of(" \t\r\n") == std::string_view::npos) {
    return make_error(ErrorCode::kMalformedJson, "the request body is empty; send a JSON object");
  }
  if (nesting_depth(body) > config.max_depth) {
    return make_error(ErrorCode::kMalformedJson, "the request nests deeper than " +
                                                     std::to_string(config.max_depth) + " levels");
  }
  json j = json::parse(body.begin(), body.end(), nullptr, false);
  if (j.is_discarded())
    return make_error(ErrorCode::kMalformedJson, "the request body is not valid JSON");
  if (!j.is_object())
    return make_error(ErrorCode::kInvalidField, "the request body must be a JSON object");
  return j;
}

std::optional<Error> only_fields(const json& obj, std::initializer_list<const char*> allowed,
                                 const std::string& where) {
  for (const auto& item : obj.items()) {
    if (std::find_if(allowed.begin(), allowed.end(),
                     [&](const char* a) { return item.key() == a; }) == allowed.end()) {
      const std::string name = where.empty() ? item.key() : where + "." + item.key();
      return make_error(ErrorCode::kInvalidField, "unknown field " + name, name);
    }
  }
  return std::nullopt;
}

// An integer field (JSON integer, or a float with an integral value is refused).
Result<long long> read_integer(const json& v, const std::string& field) {
  if (v.is_number_unsigned()) {
    if (v.get<unsigned long long>() >
        static_cast<unsigned long long>(std::numeric_limits<long long>::max())) {
      return field_error(field, "is out of range");
    }
    return static_cast<long long>(v.get<unsigned long long>());
  }
  if (v.is_number_integer()) return v.get<long long>();
  return field_error(field, "must be an integer");
}

Result<bool> read_bool(const json& obj, const char* name, bool fallback) {
  auto it = obj.find(name);
  if (it == obj.end() || it->is_null()) return fallback;
  if (!it->is_boolean()) return field_error(name, "must be true or false");
  return it->get<bool>();
}

Result<std::vector<int>> read_sides(const json& obj, const ApiConfig& config) {
  auto it = obj.find("sides");
  if (it == obj.end())
    return make_error(ErrorCode::kInvalidField, "sides is required: an array of edge counts",
                      "sides");
  if (!it->is_array()) return field_error("sides", "must be an array of integers");
  const auto& arr = *it;
  if (arr.size() < static_cast<size_t>(config.limits.min_sides) ||
      arr.size() > static_cast<size_t>(config.limits.max_sides)) {
    return make_error(ErrorCode::kUnsupportedSides,
                      "a patch needs between " + std::to_string(config.limits.min_sides) + " and " +
                          std::to_string(config.limits.max_sides) + " sides, got " +
                          std::to_string(arr.size()),
                      "sides");
  }
  std::vector<int> sides;
  long long total = 0;
  for (size_t i = 0; i < arr.size(); ++i) {
    auto v = read_integer(arr[i], "sides[" + std::to_string(i) + "]");
    if (!v) {
      Error e = v.error();
      e.field = "sides";
      return e;
    }
    if (*v < 1) {
      return make_error(ErrorCode::kSideTooSmall,
                        "side " + std::to_string(i) + " has " + std::to_string(*v) +
                            " edges; every side needs at least 1",
                        "sides");
    }
    if (*v > config.limits.max_total) {
      return make_error(ErrorCode::kTooLarge,
                        "side " + std::to_string(i) + " alone is over the limit of " +
                            std::to_string(config.limits.max_total) + " edges",
                        "sides");
    }
    total += *v;
    sides.push_back(static_cast<int>(*v));
  }
  (void)total;
  if (auto err = validate_sides(sides, config.limits)) return *err;
  return sides;
}

Result<Vec3> read_point(const json& v, const std::string& field) {
  if (!v.is_array() || v.size() < 2 || v.size() > 3)
    return field_error(field, "must be [x, y] or [x, y, z]");
  Vec3 p{0, 0, 0};
  for (size_t d = 0; d < v.size(); ++d) {
    if (!v[d].is_number()) return field_error(field, "must hold numbers");
    p[d] = v[d].get<double>();
    if (!std::isfinite(p[d])) return field_error(field, "must hold finite numbers");
  }
  return p;
}

Result<BoundarySpec> read_boundary(const json& obj) {
  BoundarySpec spec;
  auto it = obj.find("boundary");
  if (it == obj.end() || it->is_null()) return spec;
  if (!it->is_object())
    return field_error("boundary", "must be {\"corners\": [...]} or {\"points\": [...]}");
  if (auto err = only_fields(*it, {"corners", "points"}, "boundary")) return *err;
  const bool has_corners = it->contains("corners"), has_points = it->contains("points");
  if (has_corners == has_points)
    return field_error("boundary", "needs exactly one of corners or points");
  const char* name = has_corners ? "corners" : "points";
  spec.kind = has_corners ? BoundarySpec::Kind::kCorners : BoundarySpec::Kind::kPoints;
  const json& list = it->at(name);
  const std::string field = std::string("boundary.") + name;
  if (!list.is_array()) return field_error(field, "must be an array of points");
  for (size_t i = 0; i < list.size(); ++i) {
    auto p = read_point(list[i], field + "[" + std::to_string(i) + "]");
    if (!p) return p.error();
    spec.points.push_back(*p);
  }
  return spec;
}

// Decodes {"id", "permutation", "variables"} for these sides and checks it (core check_choice).
Result<PatternChoice> read_choice(const json& obj, const std::vector<int>& sides, bool required) {
  auto it = obj.find("pattern");
  if (it == obj.end() || it->is_null()) {
    if (required)
      return make_error(ErrorCode::kInvalidField,
                        "pattern is required: {id, permutation, variables}", "pattern");
    return PatternChoice{};  // id -1: use the default selection
  }
  const json& pj = *it;
  if (!pj.is_object())
    return field_error("pattern", "must be an object {id, permutation, variables}");
  if (auto err = only_fields(pj, {"id", "permutation", "variables", "key", "irregular_vertices"},
                             "pattern"))
    return *err;
  const int n = static_cast<int>(sides.size());
  PatternChoice c;
  if (!pj.contains("id"))
    return make_error(ErrorCode::kInvalidField, "pattern.id is required", "pattern.id");
  auto id = read_integer(pj["id"], "pattern.id");
  if (!id) return id.error();
  const Pattern* p = (*id >= 0 && *id < 64) ? find_pattern(n, static_cast<int>(*id)) : nullptr;
  if (!p) {
    return make_error(
        ErrorCode::kInvalidField,
        "there is no pattern " + std::to_string(*id) + " for " + std::to_string(n) + " sides",
        "pattern.id");
  }
  c.id = p->id();
  if (!pj.contains("permutation")) {
    return make_error(ErrorCode::kInvalidField, "pattern.permutation is required",
                      "pattern.permutation");
  }
  auto perm = read_integer(pj["permutation"], "pattern.permutation");
  if (!perm) return perm.error();
  if (*perm < 0 || *perm >= 2 * n) {
    return make_error(ErrorCode::kInvalidField,
                      "pattern.permutation must be between 0 and " + std::to_string(2 * n - 1),
                      "pattern.permutation");
  }
  c.permutation = static_cast<int>(*perm);
  if (!pj.contains("variables") || !pj["variables"].is_object()) {
    return field_error("pattern.variables",
                       "must be an object naming every variable of pattern " + p->key());
  }
  const json& vars = pj["variables"];
  c.variables.assign(p->num_params, 0);
  for (const auto& item : vars.items()) {
    const int j = p->parameter_index(item.key());
    if (j < 0) {
      std::string names;
      for (const auto& nm : p->data.parameters) names += (names.empty() ? "" : ", ") + nm;
      return make_error(
          ErrorCode::kUnknownVariable,
          "pattern " + p->key() + " has no variable '" + item.key() + "' (it has " + names + ")",
          "pattern.variables." + item.key());
    }
    auto v = read_integer(item.value(), "pattern.variables." + item.key());
    if (!v) return v.error();
    if (*v < 0)
      return field_error("pattern.variables." + item.key(), "must be a non-negative integer");
    if (*v > 1'000'000'000)
      return field_error("pattern.variables." + item.key(), "is out of range");
    c.variables[j] = *v;
  }
  for (const auto& nm : p->data.parameters) {
    if (!vars.contains(nm)) {
      return make_error(ErrorCode::kInvalidField, "pattern.variables is missing " + nm,
                        "pattern.variables." + nm);
    }
  }
  if (auto err = check_choice(sides, c)) return *err;
  return c;
}

Result<int> read_variable_name(const json& obj, const char* field, const std::vector<int>& sides,
                               const PatternChoice& c) {
  auto it = obj.find(field);
  if (it == obj.end() || !it->is_string()) return field_error(field, "must be a variable name");
  const Pattern* p = find_pattern(static_cast<int>(sides.size()), c.id);
  const int j = p->parameter_index(it->get<std::string>());
  if (j < 0) {
    return make_error(ErrorCode::kUnknownVariable,
                      "pattern " + p->key() + " has no variable '" + it->get<std::string>() + "'",
                      field);
  }
  return j;
}

Response render(const Quadrangulation& q, Format format, const ojson* extra_fields) {
  Response r;
  switch (format) {
    case Format::kObj:
      r.body = to_obj(q.mesh);
      r.content_type = "text/plain; charset=utf-8";
      return r;
    case Format::kSvg:
      r.body = to_svg(q);
      r.content_type = "image/svg+xml";
      return r;
    case Format::kJson:
      break;
  }
  r.body = result_json_text(q, extra_fields);
  return r;
}

Response from_error(const Error& e) {
  Response r;
  r.status = error_info(e.code).http_status;
  r.body = error_body(e);
  return r;
}

// Every alternative for the sides: the catalogue layouts, then decompositions. For N <= 6 a
// decomposition is listed only when it has strictly fewer irregular vertices than every
// single pattern; above six sides the decompositions are all there is.
Result<ojson> alternatives_list(const std::vector<int>& sides, const ApiConfig& config) {
  const int n = static_cast<int>(sides.size());
  auto alts = list_alternatives(sides, config.limits);
  if (!alts) return alts.error();
  ojson list = ojson::array();
  int fewest = std::numeric_limits<int>::max();
  for (const auto& a : *alts) {
    list.push_back(alternative_json(n, a));
    fewest = std::min(fewest, a.irregular_count);
  }
  for (const auto& d : decomposition_candidates(sides)) {
    if (d.irregular_count < fewest) list.push_back(decomposition_alternative_json(d));
  }
  return list;
}

// The result above six sides: the best decomposition (no pattern to adjust, so the controls
// are empty).
Response finish_decomposed(const std::vector<int>& sides, const BoundarySpec& boundary,
                           bool want_alternatives, bool want_controls, const ApiConfig& config,
                           Format format) {
  auto candidates = decomposition_candidates(sides);
  if (candidates.empty()) {
    return from_error(
        make_error(ErrorCode::kNoPattern, "no decomposition found for these sides", "sides"));
  }
  QuadrangulateOptions opts;
  opts.limits = config.limits;
  opts.boundary = boundary;
  auto q = realise(sides, candidates.front(), opts);
  if (!q) return from_error(q.error());
  ojson extra = ojson::object();
  if (want_alternatives) {
    ojson list = ojson::array();
    for (const auto& d : candidates) list.push_back(decomposition_alternative_json(d));
    extra["alternatives"] = std::move(list);
  }
  if (want_controls)
    extra["controls"] = {{"variables", ojson::object()}, {"transfers", ojson::array()}};
  return render(*q, format, &extra);
}

// Builds the result for a decoded, checked choice, with the optional extras.
Response finish(const std::vector<int>& sides, const PatternChoice& choice,
                const BoundarySpec& boundary, bool want_alternatives, bool want_controls,
                const ApiConfig& config, Format format) {
  QuadrangulateOptions opts;
  opts.limits = config.limits;
  opts.boundary = boundary;
  auto q = realise(sides, choice, opts);
  if (!q) return from_error(q.error());
  ojson extra = ojson::object();
  const int n = static_cast<int>(sides.size());
  if (want_alternatives) {
    auto list = alternatives_list(sides, config);
    if (!list) return from_error(list.error());
    extra["alternatives"] = std::move(*list);
  }
  if (want_controls) extra["controls"] = controls_json(n, choice, controls(sides, choice));
  return render(*q, format, &extra);
}

Response quadrangulate_json(const json& j, const ApiConfig& config, Format format) {
  if (auto err = only_fields(j, {"sides", "pattern", "boundary", "alternatives", "controls"}, ""))
    return from_error(*err);
  auto sides = read_sides(j, config);
  if (!sides) return from_error(sides.error());
  auto boundary = read_boundary(j);
  if (!boundary) return from_error(boundary.error());
  auto alts = read_bool(j, "alternatives", false);
  if (!alts) return from_error(alts.error());
  auto ctrl = read_bool(j, "controls", false);
  if (!ctrl) return from_error(ctrl.error());
  auto choice = read_choice(j, *sides, false);
  if (!choice) return from_error(choice.error());
  PatternChoice c = *choice;
  if (c.id < 0 && patterns_for(static_cast<int>(sides->size())).empty()) {
    return finish_decomposed(*sides, *boundary, *alts, *ctrl, config, format);
  }
  if (c.id < 0) {
    auto selected = select_default(*sides, config.limits, config.selection_cache.get());
    if (!selected) return from_error(selected.error());
    c = *selected;
  }
  return finish(*sides, c, *boundary, *alts, *ctrl, config, format);
}

}  // namespace

std::optional<Format> parse_format(std::string_view name) {
  if (name.empty() || name == "json") return Format::kJson;
  if (name == "obj") return Format::kObj;
  if (name == "svg") return Format::kSvg;
  return std::nullopt;
}

Response error_response(ErrorCode code, std::string message, std::string field) {
  return from_error(make_error(code, std::move(message), std::move(field)));
}

Response handle_quadrangulate(std::string_view body, const ApiConfig& config, Format format) {
  auto j = parse_body(body, config);
  if (!j) return from_error(j.error());
  return quadrangulate_json(*j, config, format);
}

Response handle_alternatives(std::string_view body, const ApiConfig& config) {
  auto j = parse_body(body, config);
  if (!j) return from_error(j.error());
  if (auto err = only_fields(*j, {"sides"}, "")) return from_error(*err);
  auto sides = read_sides(*j, config);
  if (!sides) return from_error(sides.error());
  auto list = alternatives_list(*sides, config);
  if (!list) return from_error(list.error());
  Response r;
  r.body = dump(ojson{{"sides", *sides}, {"alternatives", *list}});
  return r;
}

Response handle_adjust(std::string_view body, const ApiConfig& config, Format format) {
  auto j = parse_body(body, config);
  if (!j) return from_error(j.error());
  if (auto err = only_fields(
          *j, {"sides", "pattern", "variable", "direction", "boundary", "controls", "alternatives"},
          "")) {
    return from_error(*err);
  }
  auto sides = read_sides(*j, config);
  if (!sides) return from_error(sides.error());
  auto choice = read_choice(*j, *sides, true);
  if (!choice) return from_error(choice.error());
  auto var = read_variable_name(*j, "variable", *sides, *choice);
  if (!var) return from_error(var.error());
  auto dir = j->find("direction");
  if (dir == j->end() || !dir->is_string() || (*dir != "increase" && *dir != "decrease")) {
    return from_error(field_error("direction", "must be \"increase\" or \"decrease\""));
  }
  auto boundary = read_boundary(*j);
  if (!boundary) return from_error(boundary.error());
  auto alts = read_bool(*j, "alternatives", false);
  if (!alts) return from_error(alts.error());
  auto ctrl = read_bool(*j, "controls", false);
  if (!ctrl) return from_error(ctrl.error());
  auto next = adjust(*sides, *choice, *var,
                     *dir == "increase" ? Direction::kIncrease : Direction::kDecrease);
  if (!next) return from_error(next.error());
  return finish(*sides, *next, *boundary, *alts, *ctrl, config, format);
}

Response handle_transfer(std::string_view body, const ApiConfig& config, Format format) {
  auto j = parse_body(body, config);
  if (!j) return from_error(j.error());
  if (auto err = only_fields(
          *j, {"sides", "pattern", "from", "to", "boundary", "controls", "alternatives"}, "")) {
    return from_error(*err);
  }
  auto sides = read_sides(*j, config);
  if (!sides) return from_error(sides.error());
  auto choice = read_choice(*j, *sides, true);
  if (!choice) return from_error(choice.error());
  auto from = read_variable_name(*j, "from", *sides, *choice);
  if (!from) return from_error(from.error());
  auto to = read_variable_name(*j, "to", *sides, *choice);
  if (!to) return from_error(to.error());
  auto boundary = read_boundary(*j);
  if (!boundary) return from_error(boundary.error());
  auto alts = read_bool(*j, "alternatives", false);
  if (!alts) return from_error(alts.error());
  auto ctrl = read_bool(*j, "controls", false);
  if (!ctrl) return from_error(ctrl.error());
  auto next = transfer(*sides, *choice, *from, *to);
  if (!next) return from_error(next.error());
  return finish(*sides, *next, *boundary, *alts, *ctrl, config, format);
}

Response handle_batch(std::string_view body, const ApiConfig& config) {
  auto j = parse_body(body, config);
  if (!j) return from_error(j.error());
  if (auto err = only_fields(*j, {"requests"}, "")) return from_error(*err);
  auto it = j->find("requests");
  if (it == j->end() || !it->is_array())
    return from_error(field_error("requests", "must be an array of request bodies"));
  const json& reqs = *it;
  if (reqs.size() > config.max_batch) {
    return from_error(make_error(ErrorCode::kTooLarge,
                                 "a batch holds at most " + std::to_string(config.max_batch) +
                                     " requests, got " + std::to_string(reqs.size()),
                                 "requests"));
  }
  std::vector<std::string> parts(reqs.size());
  std::atomic<size_t> next{0};
  auto work = [&] {
    for (size_t i = next++; i < reqs.size(); i = next++) {
      const json& r = reqs[i];
      try {
        Response res = r.is_object() ? quadrangulate_json(r, config, Format::kJson)
                                     : from_error(field_error("requests[" + std::to_string(i) + "]",
                                                              "must be an object"));
        parts[i] = std::move(res.body);
      } catch (const std::exception&) {
        // A bug, not an input error: report it for this entry without taking the batch down.
        parts[i] = error_body(make_error(ErrorCode::kInternal, "internal error"));
      }
    }
  };
  const unsigned threads =
      std::max(1u, std::min<unsigned>(config.batch_threads, static_cast<unsigned>(reqs.size())));
  std::vector<std::thread> pool;
  for (unsigned t = 1; t < threads; ++t) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();
  // Results are already serialised; splice them instead of re-parsing.
  size_t size = 16;
  for (const auto& part : parts) size += part.size() + 1;
  std::string out;
  out.reserve(size);
  out += "{\"results\":[";
  for (size_t i = 0; i < parts.size(); ++i) {
    if (i) out += ',';
    out += parts[i];
  }
  out += "]}";
  Response r;
  r.body = std::move(out);
  return r;
}

Response handle_patterns() {
  static const std::string body = [] {
    ojson list = ojson::array();
    for (const auto& p : patterns()) {
      list.push_back({{"key", p.key()},
                      {"sides", p.num_sides},
                      {"id", p.id()},
                      {"variables", p.data.parameters},
                      {"columns", p.columns},
                      {"constant", p.constant},
                      {"irregular_vertices", p.irregular_count()},
                      {"default_order",
                       p.data.default_order < 0 ? ojson(nullptr) : ojson(p.data.default_order)}});
    }
    return dump(ojson{{"patterns", list}});
  }();
  Response r;
  r.body = body;
  return r;
}

}  // namespace qp::api
