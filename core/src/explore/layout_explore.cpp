// Exploring a decomposition layout: every part's pattern variables, the chord edge counts and
// the chord end positions are the variables of one integer program (paper Eq. 7-11 over all
// parts at once).
#include <algorithm>
#include <limits>
#include <map>
#include <set>
#include <stdexcept>
#include <string>

#include "qp/core/catalogue/catalogue.h"
#include "qp/core/explore/explore.h"
#include "qp/core/select/ilp.h"
#include "qp/core/topology/build_topology.h"
#include "qp/core/topology/layout.h"

namespace qp {
namespace {

struct Row {
  std::vector<std::pair<int, int>> terms;  // (var, coeff)
  LinearConstraint::Relation relation = LinearConstraint::Relation::kEqual;
  long long rhs = 0;
};

// The program of a layout: variables with current values and bounds, rows, and what is needed
// to write a solution back as a layout.
struct Model {
  std::vector<std::string> names;  // primary name per variable
  std::map<std::string, int> var;  // every name (ends sharing a vertex alias one variable)
  std::vector<long long> cur, lo, hi;
  std::vector<Row> rows;
  std::vector<int> chord_var;
  std::map<int, std::pair<int, int>> boundary_node;  // vertex -> (variable, side)
  std::map<std::pair<int, int>, int> junction_node;  // (chord, at) -> variable
  std::vector<int> part_first;                       // first variable of each part
  std::vector<std::pair<int, int>> owner;            // per variable: (part, index) or -1
  LayoutParts traced;
  std::vector<int> corner_pos;
  int total = 0;

  int add(const std::string& name, long long value, long long low, long long high) {
    names.push_back(name);
    owner.push_back({-1, -1});
    var[name] = static_cast<int>(cur.size());
    cur.push_back(value);
    lo.push_back(low);
    hi.push_back(high);
    return static_cast<int>(cur.size()) - 1;
  }
};

int side_of(const std::vector<int>& corner_pos, int vertex) {
  const int n = static_cast<int>(corner_pos.size());
  for (int s = n - 1; s >= 0; --s) {
    if (vertex >= corner_pos[s]) return s;
  }
  return 0;
}

Model make_model(const std::vector<int>& sides, const DecompositionLayout& layout) {
  Model md;
  const int n = static_cast<int>(sides.size());
  md.corner_pos.resize(n);
  for (int i = 0; i < n; ++i) {
    md.corner_pos[i] = md.total;
    md.total += sides[i];
  }
  Limits unlimited;
  unlimited.max_total = std::numeric_limits<int>::max() / 16;
  auto traced = trace_layout(sides, layout.chords, unlimited);
  if (!traced) throw std::logic_error("layout does not trace: " + traced.error().message);
  md.traced = std::move(*traced);
  const long long big = 8LL * (md.total + 16);
  // Part variables.
  for (size_t i = 0; i < md.traced.parts.size(); ++i) {
    const int m = static_cast<int>(md.traced.parts[i].sides.size());
    const Pattern* p = find_pattern(m, layout.parts[i].id);
    md.part_first.push_back(static_cast<int>(md.cur.size()));
    for (int j = 0; j < p->num_params; ++j) {
      const int v = md.add("part" + std::to_string(i) + "." + p->data.parameters[j],
                           layout.parts[i].variables[j], 0, big);
      md.owner[v] = {static_cast<int>(i), j};
    }
  }
  std::vector<char> is_corner(md.total, 0);
  for (int c : md.corner_pos) is_corner[c] = 1;
  for (size_t c = 0; c < layout.chords.size(); ++c) {
    md.chord_var.push_back(md.add("chord" + std::to_string(c), layout.chords[c].edges, 1, big));
  }
  for (size_t c = 0; c < layout.chords.size(); ++c) {
    for (bool from : {true, false}) {
      const ChordEnd& e = from ? layout.chords[c].from : layout.chords[c].to;
      const std::string name = "chord" + std::to_string(c) + (from ? ".from" : ".to");
      if (e.kind == ChordEnd::Kind::kBoundary) {
        if (is_corner[e.vertex]) continue;
        auto it = md.boundary_node.find(e.vertex);
        if (it == md.boundary_node.end()) {
          const int s = side_of(md.corner_pos, e.vertex);
          const int v = md.add(name, e.vertex - md.corner_pos[s], 1, sides[s] - 1);
          it = md.boundary_node.emplace(e.vertex, std::make_pair(v, s)).first;
        } else {
          md.var[name] = it->second.first;
        }
      } else {
        auto key = std::make_pair(e.chord, e.at);
        auto it = md.junction_node.find(key);
        if (it == md.junction_node.end()) {
          it = md.junction_node.emplace(key, md.add(name, e.at, 1, big)).first;
        } else {
          md.var[name] = it->second;
        }
      }
    }
  }
  auto ge1 = [&](int a, int b) {  // var a - var b >= 1
    md.rows.push_back({{{a, 1}, {b, -1}}, LinearConstraint::Relation::kGreaterEqual, 1});
  };
  // Order of the chord ends along every side.
  std::map<int, std::vector<std::pair<int, int>>> along_side;  // side -> (vertex, var)
  for (const auto& [vertex, vs] : md.boundary_node)
    along_side[vs.second].push_back({vertex, vs.first});
  for (auto& [s, list] : along_side) {
    std::sort(list.begin(), list.end());
    for (size_t k = 1; k < list.size(); ++k) ge1(list[k].second, list[k - 1].second);
  }
  // Order along every side of every chord, the last one before the chord's end.
  std::map<std::pair<int, bool>, std::set<std::pair<int, int>>> along_chord;
  for (size_t c = 0; c < layout.chords.size(); ++c) {
    for (bool from : {true, false}) {
      const ChordEnd& e = from ? layout.chords[c].from : layout.chords[c].to;
      if (e.kind != ChordEnd::Kind::kChord) continue;
      along_chord[{e.chord, e.left}].insert({e.at, md.junction_node.at({e.chord, e.at})});
    }
  }
  for (const auto& [key, set] : along_chord) {
    std::vector<std::pair<int, int>> list(set.begin(), set.end());
    for (size_t k = 1; k < list.size(); ++k) ge1(list[k].second, list[k - 1].second);
    ge1(md.chord_var[key.first], list.back().second);
  }
  // Chord vertex ids, to read a part corner on a chord back as (chord, at).
  std::vector<int> base(layout.chords.size() + 1, md.total);
  for (size_t c = 0; c < layout.chords.size(); ++c) {
    base[c + 1] = base[c] + layout.chords[c].edges - 1;
  }
  auto end_vertex = [&](const ChordEnd& e) {
    return e.kind == ChordEnd::Kind::kBoundary ? e.vertex : base[e.chord] + e.at - 1;
  };
  // Every part's equations, its sides written in the variables.
  for (size_t i = 0; i < md.traced.parts.size(); ++i) {
    const auto& part = md.traced.parts[i];
    const int m = static_cast<int>(part.sides.size());
    const Pattern* p = find_pattern(m, layout.parts[i].id);
    std::vector<Row> side_expr(m);
    for (int k = 0; k < m; ++k) {
      const int a = part.boundary[k].front(), b = part.boundary[k].back();
      Row& r = side_expr[k];
      auto add_term = [&](int v, int coeff) { r.terms.push_back({v, coeff}); };
      if (part.chord[k] < 0) {
        const int s = side_of(md.corner_pos, a);
        auto offset = [&](int v, int sign) {
          if (v == md.corner_pos[s]) return;  // 0
          if (is_corner[v]) {
            r.rhs -= sign * static_cast<long long>(sides[s]);  // the side's end corner
            return;
          }
          add_term(md.boundary_node.at(v).first, sign);
        };
        offset(b, 1);
        offset(a, -1);
      } else {
        const int c = part.chord[k];
        const LayoutChord& ch = layout.chords[c];
        auto offset = [&](int v, int sign) {
          if (v == end_vertex(ch.from)) return;
          if (v == end_vertex(ch.to)) {
            add_term(md.chord_var[c], sign);
            return;
          }
          add_term(md.junction_node.at({c, v - base[c] + 1}), sign);
        };
        const int sign = part.forward[k] ? 1 : -1;
        offset(b, sign);
        offset(a, -sign);
      }
    }
    // Pattern side j plays part side pi(j): side expr - A v = constant.
    for (int j = 0; j < m; ++j) {
      Row row = side_expr[permuted_side(j, layout.parts[i].permutation, m)];
      for (int k = 0; k < p->num_params; ++k) {
        if (p->columns[k][j] != 0) row.terms.push_back({md.part_first[i] + k, -p->columns[k][j]});
      }
      // The side is terms - rhs (rhs holds minus its constant part): terms - A v = c_j + rhs.
      row.rhs = p->constant[j] + row.rhs;
      row.relation = LinearConstraint::Relation::kEqual;
      md.rows.push_back(std::move(row));
    }
  }
  // The current values satisfy every row (a layout that builds).
  for (const auto& r : md.rows) {
    long long t = 0;
    for (const auto& [v, c] : r.terms) t += c * md.cur[v];
    const bool ok = r.relation == LinearConstraint::Relation::kEqual       ? t == r.rhs
                    : r.relation == LinearConstraint::Relation::kLessEqual ? t <= r.rhs
                                                                           : t >= r.rhs;
    if (!ok) throw std::logic_error("layout model does not hold for the layout itself");
  }
  return md;
}

// The program with the L1 change objective (or none, for feasibility) and `target` forced.
IntegerProgram program(const Model& md, int target, Direction direction, bool l1) {
  const int nv = static_cast<int>(md.cur.size());
  IntegerProgram ip = IntegerProgram::with_vars(l1 ? 2 * nv : nv);
  ip.maximize = false;
  for (int j = 0; j < nv; ++j) {
    ip.lower[j] = md.lo[j];
    ip.upper[j] = md.hi[j];
  }
  auto dense = [&](const Row& r) {
    LinearConstraint c;
    c.relation = r.relation;
    c.rhs = static_cast<int>(r.rhs);
    c.coeffs.assign(ip.num_vars, 0);
    for (const auto& [v, k] : r.terms) c.coeffs[v] += k;
    return c;
  };
  for (const auto& r : md.rows) ip.rows.push_back(dense(r));
  if (l1) {
    for (int j = 0; j < nv; ++j) {
      ip.objective[nv + j] = 1.0;
      ip.rows.push_back(
          dense({{{j, 1}, {nv + j, -1}}, LinearConstraint::Relation::kLessEqual, md.cur[j]}));
      ip.rows.push_back(
          dense({{{j, -1}, {nv + j, -1}}, LinearConstraint::Relation::kLessEqual, -md.cur[j]}));
    }
  }
  if (direction == Direction::kIncrease) {
    ip.lower[target] = std::max(ip.lower[target], md.cur[target] + 1);
  } else {
    ip.upper[target] = md.cur[target] - 1;
  }
  return ip;
}

// The permutation that reads a part's pattern from a start corner `shift` places later.
int shifted_permutation(int r, int m, int shift) {
  if (r < m) return ((r - shift) % m + m) % m;
  return m + ((r - m + shift) % m + m) % m;
}

// Writes solved values back as a layout (parts re-traced and matched by their corners).
DecompositionLayout write_back(const std::vector<int>& sides, const DecompositionLayout& layout,
                               const Model& md, const std::vector<long long>& x) {
  DecompositionLayout out;
  out.chords = layout.chords;
  for (size_t c = 0; c < out.chords.size(); ++c) {
    out.chords[c].edges = static_cast<int>(x[md.chord_var[c]]);
    for (ChordEnd* e : {&out.chords[c].from, &out.chords[c].to}) {
      if (e->kind == ChordEnd::Kind::kBoundary) {
        auto it = md.boundary_node.find(e->vertex);
        if (it != md.boundary_node.end()) {
          e->vertex = md.corner_pos[it->second.second] + static_cast<int>(x[it->second.first]);
        }
      } else {
        e->at = static_cast<int>(x[md.junction_node.at({e->chord, e->at})]);
      }
    }
  }
  // Old vertex -> new vertex for every part corner.
  std::vector<int> old_base(layout.chords.size() + 1, md.total),
      new_base(layout.chords.size() + 1, md.total);
  for (size_t c = 0; c < layout.chords.size(); ++c) {
    old_base[c + 1] = old_base[c] + layout.chords[c].edges - 1;
    new_base[c + 1] = new_base[c] + out.chords[c].edges - 1;
  }
  auto map_vertex = [&](int v) {
    if (v < md.total) {
      auto it = md.boundary_node.find(v);
      if (it == md.boundary_node.end()) return v;
      return md.corner_pos[it->second.second] + static_cast<int>(x[it->second.first]);
    }
    int c = 0;
    while (v >= old_base[c + 1]) ++c;
    const int at = v - old_base[c] + 1;
    return new_base[c] + static_cast<int>(x[md.junction_node.at({c, at})]) - 1;
  };
  Limits unlimited;
  unlimited.max_total = std::numeric_limits<int>::max() / 16;
  auto traced = trace_layout(sides, out.chords, unlimited);
  if (!traced)
    throw std::logic_error("an adjusted layout does not trace: " + traced.error().message);
  std::map<std::vector<int>, int> new_part;  // sorted corners -> part
  for (size_t i = 0; i < traced->parts.size(); ++i) {
    std::vector<int> key;
    for (const auto& run : traced->parts[i].boundary) key.push_back(run.front());
    std::sort(key.begin(), key.end());
    new_part[key] = static_cast<int>(i);
  }
  out.parts.assign(traced->parts.size(), PatternChoice{});
  for (size_t i = 0; i < md.traced.parts.size(); ++i) {
    const auto& old = md.traced.parts[i];
    const int m = static_cast<int>(old.sides.size());
    std::vector<int> mapped;
    for (const auto& run : old.boundary) mapped.push_back(map_vertex(run.front()));
    std::vector<int> key = mapped;
    std::sort(key.begin(), key.end());
    const int j = new_part.at(key);
    const int first = traced->parts[j].boundary[0].front();
    const int shift =
        static_cast<int>(std::find(mapped.begin(), mapped.end(), first) - mapped.begin());
    PatternChoice c = layout.parts[i];
    c.permutation = shifted_permutation(c.permutation, m, shift);
    const Pattern* p = find_pattern(m, c.id);
    for (int k = 0; k < p->num_params; ++k) c.variables[k] = x[md.part_first[i] + k];
    out.parts[j] = c;
  }
  auto check = build_layout(sides, out, unlimited);
  if (!check) throw std::logic_error("an adjusted layout does not build: " + check.error().message);
  return out;
}

}  // namespace

std::vector<std::string> layout_variables(const std::vector<int>& sides,
                                          const DecompositionLayout& layout) {
  return make_model(sides, layout).names;
}

Result<DecompositionLayout> adjust(const std::vector<int>& sides, const DecompositionLayout& layout,
                                   const std::string& variable, Direction direction) {
  const Model md = make_model(sides, layout);
  auto it = md.var.find(variable);
  if (it == md.var.end()) {
    return make_error(ErrorCode::kUnknownVariable,
                      "the layout has no variable '" + variable +
                          "' (parts: part<i>.<name>, chords: chord<c>, chord<c>.from, chord<c>.to)",
                      "variable");
  }
  const int k = it->second;
  const bool up = direction == Direction::kIncrease;
  if ((!up && md.cur[k] <= md.lo[k]) || (up && md.cur[k] >= md.hi[k])) {
    return make_error(ErrorCode::kAdjustmentInfeasible,
                      variable + " is already at its " + (up ? "largest" : "smallest") + " value",
                      "variable");
  }
  // The min-L1 program: GLPK is its solver of record.
  auto sol = solve_integer_program_glpk(program(md, k, direction, true));
  if (!sol) {
    return make_error(
        ErrorCode::kAdjustmentInfeasible,
        "no values for these sides let " + variable + (up ? " increase" : " decrease"), "variable");
  }
  sol->resize(md.cur.size());
  return write_back(sides, layout, md, *sol);
}

Result<DecompositionLayout> transfer(const std::vector<int>& sides,
                                     const DecompositionLayout& layout, const std::string& from,
                                     const std::string& to) {
  const Model md = make_model(sides, layout);
  auto part_var = [&](const std::string& name) -> std::pair<int, int> {
    auto it = md.var.find(name);
    if (it == md.var.end()) return {-1, -1};
    const auto o = md.owner[it->second];
    return o.first < 0 ? std::make_pair(-2, -2) : o;
  };
  const auto a = part_var(from), b = part_var(to);
  if (a.first == -1) {
    return make_error(ErrorCode::kUnknownVariable, "the layout has no variable '" + from + "'",
                      "from");
  }
  if (b.first == -1) {
    return make_error(ErrorCode::kUnknownVariable, "the layout has no variable '" + to + "'", "to");
  }
  if (a.first < 0 || b.first < 0 || a.first != b.first) {
    return make_error(ErrorCode::kTransferInfeasible,
                      "a transfer moves a unit between two variables of the same part", "to");
  }
  const int part = a.first;
  auto moved = transfer(md.traced.parts[part].sides, layout.parts[part], a.second, b.second);
  if (!moved) return moved.error();
  DecompositionLayout out = layout;
  out.parts[part] = *moved;
  return out;
}

LayoutControls controls(const std::vector<int>& sides, const DecompositionLayout& layout) {
  const Model md = make_model(sides, layout);
  LayoutControls c;
  c.names = md.names;
  c.values = md.cur;
  const int nv = static_cast<int>(md.cur.size());
  c.can_increase.assign(nv, false);
  c.can_decrease.assign(nv, false);
  for (int k = 0; k < nv; ++k) {
    if (md.cur[k] < md.hi[k]) {
      c.can_increase[k] =
          solve_integer_program(program(md, k, Direction::kIncrease, false)).has_value();
    }
    if (md.cur[k] > md.lo[k]) {
      c.can_decrease[k] =
          solve_integer_program(program(md, k, Direction::kDecrease, false)).has_value();
    }
  }
  for (size_t i = 0; i < md.traced.parts.size(); ++i) {
    const int m = static_cast<int>(md.traced.parts[i].sides.size());
    const Pattern* p = find_pattern(m, layout.parts[i].id);
    for (int j = 0; j < p->num_params; ++j) {
      if (layout.parts[i].variables[j] <= 0) continue;
      for (int t = 0; t < p->num_params; ++t) {
        if (t != j && p->columns[t] == p->columns[j]) {
          c.transfers.push_back({md.names[md.part_first[i] + j], md.names[md.part_first[i] + t]});
        }
      }
    }
  }
  return c;
}

}  // namespace qp
