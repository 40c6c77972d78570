// Layouts as clients write them (variables by name) read into the core's positional form
// (layout.h: resolve_layout).
#include <string>

#include "qp/core/catalogue/catalogue.h"
#include "qp/core/topology/layout.h"

namespace qp {
namespace {

constexpr long long kMaxVariable = 1'000'000'000;

Error invalid(const std::string& field, const std::string& what) {
  return make_error(ErrorCode::kInvalidField, field + " " + what, field);
}

// The choice `named` writes for a patch or part of these sides; fields named from `prefix`.
Result<PatternChoice> resolve_choice(const std::vector<int>& sides, const NamedChoice& named,
                                     const std::string& prefix) {
  const int n = static_cast<int>(sides.size());
  const Pattern* p = find_pattern(n, named.id);
  if (!p) {
    return make_error(
        ErrorCode::kInvalidField,
        "there is no pattern " + std::to_string(named.id) + " for " + std::to_string(n) + " sides",
        prefix + ".id");
  }
  PatternChoice out{p->id(), named.permutation, std::vector<long long>(p->num_params, 0)};
  std::vector<char> given(p->num_params, 0);
  const std::string vars = prefix + ".variables";
  for (const auto& [name, value] : named.variables) {
    const int j = p->parameter_index(name);
    const std::string field = vars + "." + name;
    if (j < 0) {
      std::string names;
      for (const auto& known : p->data.parameters) names += (names.empty() ? "" : ", ") + known;
      return make_error(
          ErrorCode::kUnknownVariable,
          "pattern " + p->key() + " has no variable '" + name + "' (it has " + names + ")", field);
    }
    if (value < 0) return invalid(field, "must be a non-negative integer");
    if (value > kMaxVariable) return invalid(field, "is out of range");
    out.variables[j] = value;
    given[j] = 1;
  }
  for (int j = 0; j < p->num_params; ++j) {
    if (!given[j]) {
      const std::string& name = p->data.parameters[j];
      return make_error(ErrorCode::kInvalidField, vars + " is missing " + name, vars + "." + name);
    }
  }
  return out;
}

}  // namespace

Result<Layout> resolve_layout(const std::vector<int>& sides, const NamedLayout& named,
                              const Limits& limits) {
  Layout out;
  if (!named.decomposed) {
    auto choice = resolve_choice(sides, named.pattern, "layout");
    if (!choice) return choice.error();
    out.pattern = std::move(*choice);
    return out;
  }
  out.decomposed = true;
  out.decomposition.chords = named.chords;
  auto traced = trace_layout(sides, named.chords, limits);
  if (!traced) return traced.error();
  if (named.parts.size() != traced->parts.size()) {
    return make_error(ErrorCode::kInvalidField,
                      "layout.parts must hold one choice per part: the chords cut the patch into " +
                          std::to_string(traced->parts.size()) + " parts, got " +
                          std::to_string(named.parts.size()),
                      "layout.parts");
  }
  for (size_t i = 0; i < named.parts.size(); ++i) {
    auto choice = resolve_choice(traced->parts[i].sides, named.parts[i],
                                 "layout.parts[" + std::to_string(i) + "]");
    if (!choice) return choice.error();
    out.decomposition.parts.push_back(std::move(*choice));
  }
  return out;
}

}  // namespace qp
