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

#include "qp/core/catalogue/catalogue.h"
#include "qp/core/fill/quadrangulate.h"
#include "qp/core/select/select_pattern.h"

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

  /// Optional `boundary`: {"corners": [...]}, {"points": [...]} or (with `loop` given)
  /// {"loop": [...]}, each with an optional "ring" (one point per boundary vertex; the count is
  /// checked by the core).
  FieldReader& boundary(BoundarySpec& out, std::optional<Loop>* loop = nullptr) {
    return step([&]() -> std::optional<Error> {
      if (read_boundary_) return std::nullopt;
      read_boundary_ = true;
      const json* v = find("boundary");
      if (!v) return std::nullopt;
      if (!v->is_object())
        return field_error("boundary",
                           "must be {\"corners\": [...]}, {\"points\": [...]} or {\"loop\": "
                           "[...]}");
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

  /// With `boundary.loop` (read by boundary()): the optional `corners` (loop indices) and
  /// `num_sides` (an integer or an array of them), checked by the core's validate_loop. Fixed
  /// corners (no num_sides) give `sides` (extended for an odd loop with "triangle"), which a
  /// pattern or layout is then checked against; a pattern or layout needs them fixed.
  FieldReader& loop_fields(const ApiConfig& config, ResultParams& p) {
    return step([&]() -> std::optional<Error> {
      Loop& loop = *p.loop;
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
      if (auto err = validate_loop(loop, config.limits, p.odd, p.boundary)) return err;
      const bool fixed = !loop.corners.empty() && loop.num_sides.empty();
      if (!fixed) {
        if (find("pattern") || find("layout")) {
          return make_error(ErrorCode::kInvalidField,
                            "a pattern or layout of a loop needs its corners: send the answer's "
                            "loop.corners as corners",
                            find("layout") ? "layout" : "pattern");
        }
        return std::nullopt;
      }
      std::vector<int> pins = loop.corners;
      std::sort(pins.begin(), pins.end());
      p.sides = sides_of(pins, static_cast<int>(loop.points.size()));
      if (p.odd == OddMode::kTriangle) {
        if (auto plan = plan_odd_fill(p.sides)) {
          p.sides = plan->extended;
          p.odd_fill = std::move(plan);
        }
      }
      if (auto err = validate_sides(p.sides, config.limits)) {
        Error e = *err;
        e.field = "corners";
        return e;
      }
      return std::nullopt;
    });
  }

  /// `sides`, or with `boundary.loop` the loop's fields (then `sides` must be absent).
  FieldReader& sides_or_loop(const ApiConfig& config, ResultParams& p) {
    const json* b = find("boundary");
    const bool loop = b && b->is_object() && b->contains("loop") && !(*b)["loop"].is_null();
    if (!loop) {
      return sides(config, p.sides, p.odd, &p.odd_fill)
          .absent("corners", "needs boundary.loop (corners of a loop, as loop indices)")
          .absent("num_sides", "needs boundary.loop");
    }
    return absent("sides", "give sides or boundary.loop, not both")
        .boundary(p.boundary, &p.loop)
        .loop_fields(config, p);
  }

  /// `pattern` (a choice) or `layout` (a pattern or a decomposition), at most one of them; a
  /// decomposed result's `pattern` ({"id": null, ..., "layout"}) sent back reads as its layout
  /// (without one, as no pattern: the default selection).
  FieldReader& choice_or_layout(const std::vector<int>& sides, const Limits& limits, bool required,
                                std::optional<PatternChoice>& pattern,
                                std::optional<DecompositionLayout>& layout) {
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
        auto c = read_choice(*pj, sides, "pattern");
        if (!c) return c.error();
        pattern = *c;
        return std::nullopt;
      }
      if (lj) {
        auto l = read_layout(*lj, sides, limits, "layout");
        if (!l) return l.error();
        if (l->decomposed) {
          layout = std::move(l->decomposition);
        } else {
          pattern = l->pattern;
        }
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

  /// A variable name of a decomposition layout (checked when the layout is adjusted).
  FieldReader& variable_name(const char* name, std::string& out) {
    return step([&]() -> std::optional<Error> {
      const json* v = find(name);
      if (!v || !v->is_string()) return field_error(name, "must be a variable name");
      out = v->get<std::string>();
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

  // {id, permutation, variables} for these sides, checked (core check_choice); fields are
  // named from `prefix` ("pattern", "layout", "layout.parts[2]").
  static Result<PatternChoice> read_choice(const json& pj, const std::vector<int>& sides,
                                           const std::string& prefix) {
    if (!pj.is_object())
      return field_error(prefix, "must be an object {id, permutation, variables}");
    if (auto err = only_fields(
            pj, {"id", "permutation", "variables", "key", "irregular_vertices", "kind"}, prefix))
      return *err;
    const int n = static_cast<int>(sides.size());
    const std::string id_field = prefix + ".id", perm_field = prefix + ".permutation",
                      vars_field = prefix + ".variables";
    if (!pj.contains("id"))
      return make_error(ErrorCode::kInvalidField, id_field + " is required", id_field);
    auto id = read_integer(pj["id"], id_field);
    if (!id) return id.error();
    const Pattern* p = (*id >= 0 && *id < 64) ? find_pattern(n, static_cast<int>(*id)) : nullptr;
    if (!p) {
      return make_error(
          ErrorCode::kInvalidField,
          "there is no pattern " + std::to_string(*id) + " for " + std::to_string(n) + " sides",
          id_field);
    }
    PatternChoice c;
    c.id = p->id();
    if (!pj.contains("permutation")) {
      return make_error(ErrorCode::kInvalidField, perm_field + " is required", perm_field);
    }
    auto perm = read_integer(pj["permutation"], perm_field);
    if (!perm) return perm.error();
    if (*perm < 0 || *perm >= 2 * n) {
      return make_error(ErrorCode::kInvalidField,
                        perm_field + " must be between 0 and " + std::to_string(2 * n - 1),
                        perm_field);
    }
    c.permutation = static_cast<int>(*perm);
    if (!pj.contains("variables") || !pj["variables"].is_object()) {
      return field_error(vars_field,
                         "must be an object naming every variable of pattern " + p->key());
    }
    const json& vars = pj["variables"];
    c.variables.assign(p->num_params, 0);
    for (const auto& item : vars.items()) {
      const int j = p->parameter_index(item.key());
      const std::string field = vars_field + "." + item.key();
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
        return make_error(ErrorCode::kInvalidField, vars_field + " is missing " + nm,
                          vars_field + "." + nm);
      }
    }
    if (auto err = check_choice(sides, c)) {
      Error e = *err;
      if (e.field.rfind("pattern", 0) == 0) e.field = prefix + e.field.substr(7);
      return e;
    }
    return c;
  }

  // An int field within [lo, hi].
  static Result<int> read_int(const json& obj, const char* name, const std::string& field,
                              long long lo, long long hi) {
    auto it = obj.find(name);
    if (it == obj.end()) return make_error(ErrorCode::kInvalidField, field + " is required", field);
    auto v = read_integer(*it, field);
    if (!v) return v.error();
    if (*v < lo || *v > hi) {
      return field_error(field,
                         "must be between " + std::to_string(lo) + " and " + std::to_string(hi));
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
      auto p = read_int(v, "boundary", field + ".boundary", 0, std::numeric_limits<int>::max());
      if (!p) return p.error();
      return ChordEnd::boundary(*p);
    }
    if (auto err = only_fields(v, {"chord", "at", "side"}, field)) return *err;
    auto c = read_int(v, "chord", field + ".chord", 0, std::numeric_limits<int>::max());
    if (!c) return c.error();
    auto at = read_int(v, "at", field + ".at", 0, std::numeric_limits<int>::max());
    if (!at) return at.error();
    auto side = v.find("side");
    if (side == v.end() || !side->is_string() || (*side != "left" && *side != "right")) {
      return field_error(field + ".side", "must be \"left\" or \"right\"");
    }
    return ChordEnd::on_chord(*c, *at, *side == "left");
  }

 public:
  // A layout object for these sides: a pattern ({kind?, id, permutation, variables}) or a
  // decomposition ({kind?, chords, parts}), checked; `prefix` names its fields.
  static Result<Layout> read_layout(const json& v, const std::vector<int>& sides,
                                    const Limits& limits, const std::string& prefix) {
    if (!v.is_object()) return field_error(prefix, "must be a layout object");
    Layout out;
    auto kind = v.find("kind");
    if (kind != v.end() &&
        !(kind->is_string() && (*kind == "pattern" || *kind == "decomposition"))) {
      return field_error(prefix + ".kind", "must be \"pattern\" or \"decomposition\"");
    }
    const bool decomposed =
        kind != v.end() ? *kind == "decomposition" : v.contains("chords") || v.contains("parts");
    if (!decomposed) {
      auto c = read_choice(v, sides, prefix);
      if (!c) return c.error();
      out.pattern = *c;
      return out;
    }
    if (auto err = only_fields(v, {"kind", "chords", "parts"}, prefix)) return *err;
    out.decomposed = true;
    auto chords = v.find("chords");
    if (chords == v.end() || !chords->is_array()) {
      return field_error(prefix + ".chords", "must be an array of chords {from, to, edges}");
    }
    if (chords->size() > 256) return field_error(prefix + ".chords", "holds at most 256 chords");
    auto& layout = out.decomposition;
    for (size_t i = 0; i < chords->size(); ++i) {
      const json& c = (*chords)[i];
      const std::string field = prefix + ".chords[" + std::to_string(i) + "]";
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
      auto edges = read_int(c, "edges", field + ".edges", 1, std::numeric_limits<int>::max());
      if (!edges) return edges.error();
      chord.edges = *edges;
      layout.chords.push_back(chord);
    }
    auto traced = trace_layout(sides, layout.chords, limits);
    if (!traced) {
      Error e = traced.error();
      if (e.field.rfind("layout", 0) == 0) e.field = prefix + e.field.substr(6);
      return e;
    }
    auto parts = v.find("parts");
    if (parts == v.end() || !parts->is_array()) {
      return field_error(prefix + ".parts", "must be an array with one choice per part");
    }
    if (parts->size() != traced->parts.size()) {
      return make_error(ErrorCode::kInvalidField,
                        prefix +
                            ".parts must hold one choice per part: the chords cut the patch "
                            "into " +
                            std::to_string(traced->parts.size()) + " parts, got " +
                            std::to_string(parts->size()),
                        prefix + ".parts");
    }
    for (size_t i = 0; i < parts->size(); ++i) {
      auto c = read_choice((*parts)[i], traced->parts[i].sides,
                           prefix + ".parts[" + std::to_string(i) + "]");
      if (!c) return c.error();
      layout.parts.push_back(*c);
    }
    return out;  // building it (the mesh size cap) is left to the core
  }

 private:
  const json& obj_;
  std::optional<Error> error_;
  bool read_boundary_ = false;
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
  FieldReader r(body, {"sides", "pattern", "layout", "prefer", "boundary", "geometry",
                       "alternatives", "controls", "deadline_ms", "odd", "corners", "num_sides"});
  r.odd(p.odd)
      .sides_or_loop(config, p)
      .boundary(p.boundary)
      .geometry(p.geometry)
      .flag("alternatives", p.alternatives)
      .flag("controls", p.controls)
      .deadline(p.deadline_ms)
      .prefer(p.prefer)
      .choice_or_layout(p.sides, config.limits, false, p.pattern, p.layout);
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
  FieldReader r(body,
                {"sides", "pattern", "layout", "variable", "direction", "boundary", "geometry",
                 "controls", "alternatives", "deadline_ms", "odd", "corners", "num_sides"});
  r.odd(q.odd).sides_or_loop(config, q).choice_or_layout(q.sides, config.limits, true, q.pattern,
                                                         q.layout);
  if (q.layout) {
    r.variable_name("variable", p.variable_name);
  } else {
    r.variable("variable", q.sides, q.pattern, p.variable);
  }
  r.direction(p.direction)
      .boundary(q.boundary)
      .geometry(q.geometry)
      .flag("alternatives", q.alternatives)
      .flag("controls", q.controls)
      .deadline(q.deadline_ms);
  return r.finish(std::move(p));
}

Result<TransferParams> parse_transfer(const json& body, const ApiConfig& config) {
  TransferParams p;
  ResultParams& q = p.result;
  FieldReader r(body, {"sides", "pattern", "layout", "from", "to", "boundary", "geometry",
                       "controls", "alternatives", "deadline_ms", "odd", "corners", "num_sides"});
  r.odd(q.odd).sides_or_loop(config, q).choice_or_layout(q.sides, config.limits, true, q.pattern,
                                                         q.layout);
  if (q.layout) {
    r.variable_name("from", p.from_name).variable_name("to", p.to_name);
  } else {
    r.variable("from", q.sides, q.pattern, p.from).variable("to", q.sides, q.pattern, p.to);
  }
  r.boundary(q.boundary)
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
