// Request decoding. Parsing never throws at the edge: json::parse runs with exceptions off, and
// every field goes through a FieldReader step that turns a wrong type or value into a typed
// Error naming the field. A reader stops at its first error; later steps are skipped.
#include "request_params.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <initializer_list>
#include <limits>
#include <optional>
#include <string>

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

  /// Optional `geometry`: "smooth" (default) or "laplacian".
  FieldReader& geometry(Geometry& out) {
    return step([&]() -> std::optional<Error> {
      const json* v = find("geometry");
      if (!v) return std::nullopt;
      if (!v->is_string() || (*v != "smooth" && *v != "laplacian"))
        return field_error("geometry", "must be \"smooth\" or \"laplacian\"");
      out = *v == "laplacian" ? Geometry::kLaplacian : Geometry::kSmooth;
      return std::nullopt;
    });
  }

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

  /// `sides`: required array of integers (the core checks their values: validate_sides).
  /// Integers beyond int's range are saturated, which keeps their verdict (too_large,
  /// side_too_small).
  FieldReader& sides(std::vector<int>& out) {
    return step([&]() -> std::optional<Error> {
      const json* v = find("sides");
      if (!v) {
        return make_error(ErrorCode::kInvalidField, "sides is required: an array of edge counts",
                          "sides");
      }
      if (!v->is_array()) return field_error("sides", "must be an array of integers");
      out.clear();
      for (size_t i = 0; i < v->size(); ++i) {
        auto count = read_integer((*v)[i], "sides[" + std::to_string(i) + "]");
        if (!count) {
          Error e = count.error();
          e.field = "sides";
          return e;
        }
        out.push_back(static_cast<int>(std::clamp<long long>(
            *count, std::numeric_limits<int>::min(), std::numeric_limits<int>::max())));
      }
      return std::nullopt;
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

  /// Optional `boundary`: {"corners": [...]}, {"points": [...]} or (where `loop` is given)
  /// {"loop": [...]}, each with an optional "ring" (one point per boundary vertex; the count is
  /// checked by the core). Read once: a second call does nothing.
  FieldReader& boundary(BoundarySpec& out, std::optional<Loop>* loop = nullptr) {
    return step([&]() -> std::optional<Error> {
      if (read_boundary_) return std::nullopt;
      read_boundary_ = true;
      const json* v = find("boundary");
      if (!v) return std::nullopt;
      if (!v->is_object()) {
        return field_error(
            "boundary", "must be {\"corners\": [...]}, {\"points\": [...]} or {\"loop\": [...]}");
      }
      if (auto err = only_fields(*v, {"corners", "points", "loop", "ring"}, "boundary")) return err;
      const int given =
          static_cast<int>(v->contains("corners")) + v->contains("points") + v->contains("loop");
      if (given != 1)
        return field_error("boundary", "needs exactly one of corners, points or loop");
      const char* name = v->contains("corners")  ? "corners"
                         : v->contains("points") ? "points"
                                                 : "loop";
      const std::string field = std::string("boundary.") + name;
      const json& list = v->at(name);
      if (!list.is_array()) return field_error(field, "must be an array of points");
      if (std::string(name) == "loop") {
        if (!loop) return field_error(field, "is not taken by this route");
        loop->emplace();
        if (auto err = read_points(list, field, (*loop)->points)) return err;
      } else {
        out.kind =
            v->contains("corners") ? BoundarySpec::Kind::kCorners : BoundarySpec::Kind::kPoints;
        if (auto err = read_points(list, field, out.points)) return err;
      }
      if (const auto ring = v->find("ring"); ring != v->end() && !ring->is_null()) {
        if (!ring->is_array()) return field_error("boundary.ring", "must be an array of points");
        if (auto err = read_points(*ring, "boundary.ring", out.ring)) return err;
      }
      return std::nullopt;
    });
  }

  /// A field that must not be given here (`why` completes the message).
  FieldReader& absent(const char* name, const char* why) {
    return step([&]() -> std::optional<Error> {
      if (!find(name)) return std::nullopt;
      return field_error(name, why);
    });
  }

  /// With `boundary.loop`: the optional `corners` (loop indices) and `num_sides` (an integer
  /// or an array of them), as written (the core checks them: validate_loop).
  FieldReader& loop_fields(Loop& loop) {
    return step([&]() -> std::optional<Error> {
      if (const json* v = find("corners")) {
        if (!v->is_array()) return field_error("corners", "must be an array of loop indices");
        for (size_t k = 0; k < v->size(); ++k) {
          auto c = read_integer((*v)[k], "corners[" + std::to_string(k) + "]");
          if (!c) return c.error();
          loop.corners.push_back(
              *c < 0 || *c > std::numeric_limits<int>::max() ? -1 : static_cast<int>(*c));
        }
      }
      if (const json* v = find("num_sides")) {
        const bool list = v->is_array();
        if (list && v->empty()) return field_error("num_sides", "must not be empty");
        for (size_t k = 0; k < (list ? v->size() : 1); ++k) {
          auto n = read_integer(list ? (*v)[k] : *v, "num_sides");
          if (!n) return field_error("num_sides", "must be an integer or an array of integers");
          loop.num_sides.push_back(static_cast<int>(std::clamp<long long>(*n, -1, 1 << 20)));
        }
      }
      return std::nullopt;
    });
  }

  /// `sides`, or with `boundary.loop` the loop and its fields (then `sides` must be absent).
  FieldReader& sides_or_loop(ResultParams& p) {
    const json* b = find("boundary");
    const bool loop = b && b->is_object() && b->contains("loop") && !(*b)["loop"].is_null();
    if (!loop) {
      return sides(p.sides)
          .absent("corners", "needs boundary.loop (corners of a loop, as loop indices)")
          .absent("num_sides", "needs boundary.loop");
    }
    absent("sides", "give sides or boundary.loop, not both").boundary(p.boundary, &p.loop);
    if (!p.loop) return *this;
    return loop_fields(*p.loop);
  }

  /// `pattern` (a choice) or `layout` (a pattern or a decomposition), at most one of them, as
  /// written (the core resolves and checks them); a decomposed result's `pattern` ({"id": null,
  /// ..., "layout"}) sent back reads as its layout (without one, as no pattern: the default
  /// selection). `as_pattern` tells a choice read from `pattern`.
  FieldReader& choice_or_layout(bool required, std::optional<NamedLayout>& out, bool& as_pattern) {
    return step([&]() -> std::optional<Error> {
      const json* pj = find("pattern");
      const json* lj = find("layout");
      if (pj && pj->is_object() && pj->contains("id") && (*pj)["id"].is_null()) {
        auto inner = pj->find("layout");
        if (!lj && inner != pj->end() && !inner->is_null()) {
          lj = &*inner;
        }
        pj = nullptr;
        if (!lj && required) {
          return make_error(ErrorCode::kInvalidField,
                            "pattern.id is null (a decomposition): send its layout", "pattern.id");
        }
      }
      if (pj && lj) {
        return make_error(ErrorCode::kInvalidField, "give pattern or layout, not both", "layout");
      }
      if (pj) {
        NamedLayout layout;
        if (auto err = read_choice(*pj, "pattern", layout.pattern)) return err;
        out = std::move(layout);
        as_pattern = true;
        return std::nullopt;
      }
      if (lj) {
        auto l = read_layout(*lj);
        if (!l) return l.error();
        out = std::move(*l);
        return std::nullopt;
      }
      if (required) {
        return make_error(ErrorCode::kInvalidField,
                          "pattern is required: {id, permutation, variables} (or a layout from a "
                          "result)",
                          "pattern");
      }
      return std::nullopt;
    });
  }

  /// Optional `prefer`: "paper" (default), "fewest_singularities" or "quality".
  FieldReader& prefer(Prefer& out) {
    return step([&]() -> std::optional<Error> {
      const json* v = find("prefer");
      if (!v) return std::nullopt;
      if (v->is_string()) {
        const auto& s = v->get_ref<const std::string&>();
        if (s == "paper") out = Prefer::kPaper;
        if (s == "fewest_singularities") out = Prefer::kFewestSingularities;
        if (s == "quality") out = Prefer::kQuality;
        if (s == "paper" || s == "fewest_singularities" || s == "quality") return std::nullopt;
      }
      return field_error("prefer", "must be \"paper\", \"fewest_singularities\" or \"quality\"");
    });
  }

  /// A variable name (the core looks it up in the layout it edits).
  FieldReader& variable_name(const char* name, std::string& out) {
    return step([&]() -> std::optional<Error> {
      const json* v = find(name);
      if (!v || !v->is_string()) return field_error(name, "must be a variable name");
      out = v->get<std::string>();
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

  // {id, permutation, variables} as written (integers; variables by name); fields are named
  // from `prefix` ("pattern", "layout", "layout.parts[2]").
  static std::optional<Error> read_choice(const json& pj, const std::string& prefix,
                                          NamedChoice& out) {
    if (!pj.is_object())
      return field_error(prefix, "must be an object {id, permutation, variables}");
    if (auto err = only_fields(
            pj, {"id", "permutation", "variables", "key", "irregular_vertices", "kind"}, prefix))
      return *err;
    auto id = read_int(pj, "id", prefix + ".id");
    if (!id) return id.error();
    out.id = *id;
    auto perm = read_int(pj, "permutation", prefix + ".permutation");
    if (!perm) return perm.error();
    out.permutation = *perm;
    const std::string vars_field = prefix + ".variables";
    if (!pj.contains("variables") || !pj["variables"].is_object()) {
      return field_error(vars_field, "must be an object naming every variable of the pattern");
    }
    for (const auto& item : pj["variables"].items()) {
      auto v = read_integer(item.value(), vars_field + "." + item.key());
      if (!v) return v.error();
      out.variables.emplace_back(item.key(), *v);
    }
    return std::nullopt;
  }

  // A required integer field that fits in an int (the core checks its value).
  static Result<int> read_int(const json& obj, const char* name, const std::string& field) {
    auto it = obj.find(name);
    if (it == obj.end()) return make_error(ErrorCode::kInvalidField, field + " is required", field);
    auto v = read_integer(*it, field);
    if (!v) return v.error();
    if (*v < std::numeric_limits<int>::min() || *v > std::numeric_limits<int>::max()) {
      return field_error(field, "is out of range");
    }
    return static_cast<int>(*v);
  }

  // {"boundary": p} or {"chord": c, "at": t, "side": "left" | "right"}.
  static Result<ChordEnd> read_end(const json& v, const std::string& field) {
    if (!v.is_object()) {
      return field_error(field, "must be {\"boundary\": p} or {\"chord\", \"at\", \"side\"}");
    }
    if (v.contains("boundary")) {
      if (auto err = only_fields(v, {"boundary"}, field)) return *err;
      auto p = read_int(v, "boundary", field + ".boundary");
      if (!p) return p.error();
      return ChordEnd::boundary(*p);
    }
    if (auto err = only_fields(v, {"chord", "at", "side"}, field)) return *err;
    auto c = read_int(v, "chord", field + ".chord");
    if (!c) return c.error();
    auto at = read_int(v, "at", field + ".at");
    if (!at) return at.error();
    auto side = v.find("side");
    if (side == v.end() || !side->is_string() || (*side != "left" && *side != "right")) {
      return field_error(field + ".side", "must be \"left\" or \"right\"");
    }
    return ChordEnd::on_chord(*c, *at, *side == "left");
  }

  // {from, to, edges}.
  static Result<LayoutChord> read_chord(const json& c, const std::string& field) {
    if (!c.is_object()) return field_error(field, "must be an object {from, to, edges}");
    if (auto err = only_fields(c, {"from", "to", "edges"}, field)) return *err;
    LayoutChord chord;
    for (bool from : {true, false}) {
      const char* name = from ? "from" : "to";
      auto it = c.find(name);
      if (it == c.end()) {
        return make_error(ErrorCode::kInvalidField, field + "." + name + " is required",
                          field + "." + name);
      }
      auto e = read_end(*it, field + "." + name);
      if (!e) return e.error();
      (from ? chord.from : chord.to) = *e;
    }
    auto edges = read_int(c, "edges", field + ".edges");
    if (!edges) return edges.error();
    chord.edges = *edges;
    return chord;
  }

 public:
  // A layout object as written: a pattern ({kind?, id, permutation, variables}) or a
  // decomposition ({kind?, chords, parts}); fields are named from "layout".
  static Result<NamedLayout> read_layout(const json& v) {
    const std::string prefix = "layout";
    if (!v.is_object()) return field_error(prefix, "must be a layout object");
    NamedLayout out;
    auto kind = v.find("kind");
    if (kind != v.end() &&
        !(kind->is_string() && (*kind == "pattern" || *kind == "decomposition"))) {
      return field_error(prefix + ".kind", "must be \"pattern\" or \"decomposition\"");
    }
    const bool decomposed =
        kind != v.end() ? *kind == "decomposition" : v.contains("chords") || v.contains("parts");
    if (!decomposed) {
      if (auto err = read_choice(v, prefix, out.pattern)) return *err;
      return out;
    }
    if (auto err = only_fields(v, {"kind", "chords", "parts"}, prefix)) return *err;
    out.decomposed = true;
    auto chords = v.find("chords");
    if (chords == v.end() || !chords->is_array()) {
      return field_error(prefix + ".chords", "must be an array of chords {from, to, edges}");
    }
    for (size_t i = 0; i < chords->size(); ++i) {
      auto chord = read_chord((*chords)[i], prefix + ".chords[" + std::to_string(i) + "]");
      if (!chord) return chord.error();
      out.chords.push_back(*chord);
    }
    auto parts = v.find("parts");
    if (parts == v.end() || !parts->is_array()) {
      return field_error(prefix + ".parts", "must be an array with one choice per part");
    }
    for (size_t i = 0; i < parts->size(); ++i) {
      out.parts.emplace_back();
      if (auto err = read_choice((*parts)[i], prefix + ".parts[" + std::to_string(i) + "]",
                                 out.parts.back())) {
        return *err;
      }
    }
    return out;
  }

 private:
  const json& obj_;
  std::optional<Error> error_;
  bool read_boundary_ = false;
};

}  // namespace

std::optional<std::vector<int>> plain_sides_body(std::string_view body, const ApiConfig& config) {
  if (config.max_depth < 2) return std::nullopt;
  size_t i = 0;
  const auto skip_space = [&] {
    while (i < body.size() &&
           (body[i] == ' ' || body[i] == '\t' || body[i] == '\n' || body[i] == '\r')) {
      ++i;
    }
  };
  const auto take = [&](std::string_view text) {
    skip_space();
    if (body.substr(i, text.size()) != text) return false;
    i += text.size();
    return true;
  };
  if (!take("{") || !take("\"sides\"") || !take(":") || !take("[")) return std::nullopt;
  std::vector<int> sides;
  for (;;) {
    skip_space();
    const bool negative = i < body.size() && body[i] == '-';
    if (negative) ++i;
    const size_t first = i;
    long long value = 0;
    while (i < body.size() && body[i] >= '0' && body[i] <= '9' && i - first < 10) {
      value = value * 10 + (body[i] - '0');
      ++i;
    }
    const size_t digits = i - first;
    // At most nine digits (an int), no leading zero, no "-0"; anything else takes the JSON path.
    if (digits == 0 || digits > 9 || (body[first] == '0' && (digits > 1 || negative))) {
      return std::nullopt;
    }
    sides.push_back(static_cast<int>(negative ? -value : value));
    skip_space();
    if (i >= body.size() || body[i] != ',') break;
    ++i;
  }
  if (!take("]") || !take("}")) return std::nullopt;
  skip_space();
  if (i != body.size()) return std::nullopt;
  return sides;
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

Result<ResultParams> parse_quadrangulate(const json& body) {
  ResultParams p;
  FieldReader r(body, {"sides", "pattern", "layout", "prefer", "boundary", "geometry",
                       "alternatives", "controls", "deadline_ms", "odd", "corners", "num_sides"});
  r.odd(p.odd)
      .sides_or_loop(p)
      .boundary(p.boundary)
      .geometry(p.geometry)
      .flag("alternatives", p.alternatives)
      .flag("controls", p.controls)
      .deadline(p.deadline_ms)
      .prefer(p.prefer)
      .choice_or_layout(false, p.layout, p.layout_as_pattern);
  return r.finish(std::move(p));
}

Result<AlternativesParams> parse_alternatives(const json& body) {
  AlternativesParams p;
  FieldReader r(body, {"sides", "deadline_ms"});
  r.sides(p.sides).deadline(p.deadline_ms);
  return r.finish(std::move(p));
}

Result<AdjustParams> parse_adjust(const json& body) {
  AdjustParams p;
  ResultParams& q = p.result;
  FieldReader r(body,
                {"sides", "pattern", "layout", "variable", "direction", "boundary", "geometry",
                 "controls", "alternatives", "deadline_ms", "odd", "corners", "num_sides"});
  r.odd(q.odd)
      .sides_or_loop(q)
      .choice_or_layout(true, q.layout, q.layout_as_pattern)
      .variable_name("variable", p.variable)
      .direction(p.direction)
      .boundary(q.boundary)
      .geometry(q.geometry)
      .flag("alternatives", q.alternatives)
      .flag("controls", q.controls)
      .deadline(q.deadline_ms);
  return r.finish(std::move(p));
}

Result<TransferParams> parse_transfer(const json& body) {
  TransferParams p;
  ResultParams& q = p.result;
  FieldReader r(body, {"sides", "pattern", "layout", "from", "to", "boundary", "geometry",
                       "controls", "alternatives", "deadline_ms", "odd", "corners", "num_sides"});
  r.odd(q.odd)
      .sides_or_loop(q)
      .choice_or_layout(true, q.layout, q.layout_as_pattern)
      .variable_name("from", p.from)
      .variable_name("to", p.to)
      .boundary(q.boundary)
      .geometry(q.geometry)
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
