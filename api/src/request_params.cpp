// Request decoding. Parsing never throws at the edge: json::parse runs with exceptions off, and
// every field goes through a FieldReader step that turns a wrong type or value into a typed
// Error naming the field. A reader stops at its first error; later steps are skipped.
#include "request_params.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <initializer_list>
#include <limits>
#include <string>

#include "qp/core/catalogue.h"
#include "qp/core/quadrangulate.h"
#include "qp/core/select_pattern.h"

namespace qp::api::detail {
namespace {

using nlohmann::json;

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

// A JSON integer (a float, even with an integral value, is refused).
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

// Reads the fields of one object in a fixed order. Each step runs only while no earlier step
// (or the unknown-field check) failed; finish() hands back the value or the first error.
class FieldReader {
 public:
  FieldReader(const json& obj, std::initializer_list<const char*> allowed)
      : obj_(obj), error_(only_fields(obj, allowed, "")) {}

  /// Optional `odd`: "error" (default) or "triangle".
  FieldReader& odd(OddMode& out) {
    return step([&]() -> std::optional<Error> {
      const json* v = find("odd");
      if (!v) return std::nullopt;
      if (!v->is_string() || (*v != "error" && *v != "triangle"))
        return field_error("odd", "must be \"error\" or \"triangle\"");
      out = *v == "triangle" ? OddMode::kTriangle : OddMode::kError;
      return std::nullopt;
    });
  }

  /// `sides`: required array of edge counts, checked against the limits. With `odd` triangle
  /// and an odd total, `out` becomes the extended sides and `fill` the plan (odd_loops.h).
  FieldReader& sides(const ApiConfig& config, std::vector<int>& out, OddMode odd = OddMode::kError,
                     std::optional<OddFill>* fill = nullptr) {
    return step([&]() -> std::optional<Error> {
      const json* v = find("sides");
      if (!v) {
        return make_error(ErrorCode::kInvalidField, "sides is required: an array of edge counts",
                          "sides");
      }
      if (!v->is_array()) return field_error("sides", "must be an array of integers");
      const auto& limits = config.limits;
      if (v->size() < static_cast<size_t>(limits.min_sides) ||
          v->size() > static_cast<size_t>(limits.max_sides)) {
        return make_error(ErrorCode::kUnsupportedSides,
                          "a patch needs between " + std::to_string(limits.min_sides) + " and " +
                              std::to_string(limits.max_sides) + " sides, got " +
                              std::to_string(v->size()),
                          "sides");
      }
      out.clear();
      for (size_t i = 0; i < v->size(); ++i) {
        auto count = read_integer((*v)[i], "sides[" + std::to_string(i) + "]");
        if (!count) {
          Error e = count.error();
          e.field = "sides";
          return e;
        }
        if (*count < 1) {
          return make_error(ErrorCode::kSideTooSmall,
                            "side " + std::to_string(i) + " has " + std::to_string(*count) +
                                " edges; every side needs at least 1",
                            "sides");
        }
        if (*count > limits.max_total) {
          return make_error(ErrorCode::kTooLarge,
                            "side " + std::to_string(i) + " alone is over the limit of " +
                                std::to_string(limits.max_total) + " edges",
                            "sides");
        }
        out.push_back(static_cast<int>(*count));
      }
      if (odd == OddMode::kTriangle && fill) {
        if (auto plan = plan_odd_fill(out)) {
          out = plan->extended;
          *fill = std::move(plan);
        }
      }
      return validate_sides(out, limits);
    });
  }

  /// Optional boolean.
  FieldReader& flag(const char* name, bool& out) {
    return step([&]() -> std::optional<Error> {
      const json* v = find(name);
      if (!v) return std::nullopt;
      if (!v->is_boolean()) return field_error(name, "must be true or false");
      out = v->get<bool>();
      return std::nullopt;
    });
  }

  /// Optional `deadline_ms`: a positive integer number of milliseconds.
  FieldReader& deadline(std::optional<long long>& out) {
    return step([&]() -> std::optional<Error> {
      const json* v = find("deadline_ms");
      if (!v) return std::nullopt;
      auto ms = read_integer(*v, "deadline_ms");
      if (!ms) return ms.error();
      if (*ms < 1) return field_error("deadline_ms", "must be a positive number of milliseconds");
      out = *ms;
      return std::nullopt;
    });
  }

  /// Optional `boundary`: {"corners": [...]} or {"points": [...]}, either with an optional
  /// "ring" (one point per boundary vertex; the count is checked by the core).
  FieldReader& boundary(BoundarySpec& out) {
    return step([&]() -> std::optional<Error> {
      const json* v = find("boundary");
      if (!v) return std::nullopt;
      if (!v->is_object())
        return field_error("boundary", "must be {\"corners\": [...]} or {\"points\": [...]}");
      if (auto err = only_fields(*v, {"corners", "points", "ring"}, "boundary")) return err;
      const bool has_corners = v->contains("corners"), has_points = v->contains("points");
      if (has_corners == has_points)
        return field_error("boundary", "needs exactly one of corners or points");
      const char* name = has_corners ? "corners" : "points";
      out.kind = has_corners ? BoundarySpec::Kind::kCorners : BoundarySpec::Kind::kPoints;
      const json& list = v->at(name);
      const std::string field = std::string("boundary.") + name;
      if (!list.is_array()) return field_error(field, "must be an array of points");
      if (auto err = read_points(list, field, out.points)) return err;
      if (const auto ring = v->find("ring"); ring != v->end() && !ring->is_null()) {
        if (!ring->is_array()) return field_error("boundary.ring", "must be an array of points");
        if (auto err = read_points(*ring, "boundary.ring", out.ring)) return err;
      }
      return std::nullopt;
    });
  }

  /// `pattern`: {id, permutation, variables} for these sides, checked (core check_choice).
  FieldReader& pattern(const std::vector<int>& sides, bool required,
                       std::optional<PatternChoice>& out) {
    return step([&]() -> std::optional<Error> {
      const json* v = find("pattern");
      if (!v) {
        if (!required) return std::nullopt;
        return make_error(ErrorCode::kInvalidField,
                          "pattern is required: {id, permutation, variables}", "pattern");
      }
      auto choice = read_choice(*v, sides);
      if (!choice) return choice.error();
      out = *choice;
      return std::nullopt;
    });
  }

  /// A variable name of the (already read) pattern, as its parameter index.
  FieldReader& variable(const char* name, const std::vector<int>& sides,
                        const std::optional<PatternChoice>& choice, int& out) {
    return step([&]() -> std::optional<Error> {
      const json* v = find(name);
      if (!v || !v->is_string()) return field_error(name, "must be a variable name");
      const Pattern* p = find_pattern(static_cast<int>(sides.size()), choice->id);
      const std::string& given = v->get_ref<const std::string&>();
      const int j = p->parameter_index(given);
      if (j < 0) {
        return make_error(ErrorCode::kUnknownVariable,
                          "pattern " + p->key() + " has no variable '" + given + "'", name);
      }
      out = j;
      return std::nullopt;
    });
  }

  /// `direction`: "increase" or "decrease".
  FieldReader& direction(Direction& out) {
    return step([&]() -> std::optional<Error> {
      const json* v = find("direction");
      if (!v || !v->is_string() || (*v != "increase" && *v != "decrease"))
        return field_error("direction", "must be \"increase\" or \"decrease\"");
      out = *v == "increase" ? Direction::kIncrease : Direction::kDecrease;
      return std::nullopt;
    });
  }

  /// `requests`: an array of at most max_batch entries.
  FieldReader& requests(const ApiConfig& config, const json*& out) {
    return step([&]() -> std::optional<Error> {
      const json* v = find("requests");
      if (!v || !v->is_array())
        return field_error("requests", "must be an array of request bodies");
      if (v->size() > config.max_batch) {
        return make_error(ErrorCode::kTooLarge,
                          "a batch holds at most " + std::to_string(config.max_batch) +
                              " requests, got " + std::to_string(v->size()),
                          "requests");
      }
      out = v;
      return std::nullopt;
    });
  }

  template <class T>
  Result<T> finish(T value) {
    if (error_) return *error_;
    return value;
  }

 private:
  template <class Step>
  FieldReader& step(Step&& run) {
    if (!error_) error_ = run();
    return *this;
  }

  static std::optional<Error> read_points(const json& list, const std::string& field,
                                          std::vector<Vec3>& out) {
    out.clear();
    for (size_t i = 0; i < list.size(); ++i) {
      auto p = read_point(list[i], field + "[" + std::to_string(i) + "]");
      if (!p) return p.error();
      out.push_back(*p);
    }
    return std::nullopt;
  }

  // The field, or nullptr when it is absent or null (null means "not given").
  const json* find(const char* name) const {
    auto it = obj_.find(name);
    return it == obj_.end() || it->is_null() ? nullptr : &*it;
  }

  static Result<PatternChoice> read_choice(const json& pj, const std::vector<int>& sides) {
    if (!pj.is_object())
      return field_error("pattern", "must be an object {id, permutation, variables}");
    if (auto err = only_fields(pj, {"id", "permutation", "variables", "key", "irregular_vertices"},
                               "pattern"))
      return *err;
    const int n = static_cast<int>(sides.size());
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
    PatternChoice c;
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
      const std::string field = "pattern.variables." + item.key();
      if (j < 0) {
        std::string names;
        for (const auto& nm : p->data.parameters) names += (names.empty() ? "" : ", ") + nm;
        return make_error(
            ErrorCode::kUnknownVariable,
            "pattern " + p->key() + " has no variable '" + item.key() + "' (it has " + names + ")",
            field);
      }
      auto v = read_integer(item.value(), field);
      if (!v) return v.error();
      if (*v < 0) return field_error(field, "must be a non-negative integer");
      if (*v > 1'000'000'000) return field_error(field, "is out of range");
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

  const json& obj_;
  std::optional<Error> error_;
};

}  // namespace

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

Result<ResultParams> parse_quadrangulate(const json& body, const ApiConfig& config) {
  ResultParams p;
  FieldReader r(body,
                {"sides", "pattern", "boundary", "alternatives", "controls", "deadline_ms", "odd"});
  r.odd(p.odd)
      .sides(config, p.sides, p.odd, &p.odd_fill)
      .boundary(p.boundary)
      .flag("alternatives", p.alternatives)
      .flag("controls", p.controls)
      .deadline(p.deadline_ms)
      .pattern(p.sides, false, p.pattern);
  return r.finish(std::move(p));
}

Result<AlternativesParams> parse_alternatives(const json& body, const ApiConfig& config) {
  AlternativesParams p;
  FieldReader r(body, {"sides", "deadline_ms"});
  r.sides(config, p.sides).deadline(p.deadline_ms);
  return r.finish(std::move(p));
}

Result<AdjustParams> parse_adjust(const json& body, const ApiConfig& config) {
  AdjustParams p;
  ResultParams& q = p.result;
  FieldReader r(body, {"sides", "pattern", "variable", "direction", "boundary", "controls",
                       "alternatives", "deadline_ms", "odd"});
  r.odd(q.odd)
      .sides(config, q.sides, q.odd, &q.odd_fill)
      .pattern(q.sides, true, q.pattern)
      .variable("variable", q.sides, q.pattern, p.variable)
      .direction(p.direction)
      .boundary(q.boundary)
      .flag("alternatives", q.alternatives)
      .flag("controls", q.controls)
      .deadline(q.deadline_ms);
  return r.finish(std::move(p));
}

Result<TransferParams> parse_transfer(const json& body, const ApiConfig& config) {
  TransferParams p;
  ResultParams& q = p.result;
  FieldReader r(body, {"sides", "pattern", "from", "to", "boundary", "controls", "alternatives",
                       "deadline_ms", "odd"});
  r.odd(q.odd)
      .sides(config, q.sides, q.odd, &q.odd_fill)
      .pattern(q.sides, true, q.pattern)
      .variable("from", q.sides, q.pattern, p.from)
      .variable("to", q.sides, q.pattern, p.to)
      .boundary(q.boundary)
      .flag("alternatives", q.alternatives)
      .flag("controls", q.controls)
      .deadline(q.deadline_ms);
  return r.finish(std::move(p));
}

Result<BatchParams> parse_batch(const json& body, const ApiConfig& config) {
  BatchParams p;
  FieldReader r(body, {"requests", "deadline_ms"});
  r.requests(config, p.requests).deadline(p.deadline_ms);
  return r.finish(p);
}

}  // namespace qp::api::detail
