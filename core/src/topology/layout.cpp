// Layout stage: traces the arrangement of a decomposition's chords (a planar graph given by
// its rotation system: at a boundary vertex the chords lie between the next and the previous
// boundary edge, at a chord vertex the attachments lie left or right of the chord), checks
// that it subdivides the disk (Euler's formula, the outer face is the boundary), and welds
// one catalogue mesh per face into the merged mesh.
#include "qp/core/topology/layout.h"

#include <algorithm>
#include <array>
#include <limits>
#include <optional>
#include <string>
#include <utility>

#include "qp/core/catalogue/catalogue.h"
#include "qp/core/select/select_pattern.h"
#include "qp/core/topology/build_topology.h"

namespace qp {
namespace {

constexpr int kMaxChords = 256;

Error chord_error(size_t c, const std::string& what, const std::string& sub = {}) {
  const std::string field = "layout.chords[" + std::to_string(c) + "]" + sub;
  return make_error(ErrorCode::kInvalidField, field + ": " + what, field);
}

std::string end_name(bool from) { return from ? ".from" : ".to"; }

// check_choice's fields renamed from "pattern..." to `prefix...`.
Error rename_field(Error e, const std::string& prefix) {
  if (e.field.rfind("pattern", 0) == 0) e.field = prefix + e.field.substr(7);
  return e;
}

}  // namespace

long long pattern_face_count(int num_sides, const PatternChoice& choice) {
  const Pattern* p = find_pattern(num_sides, choice.id);
  if (!p || static_cast<int>(choice.variables.size()) != p->num_params) return 0;
  const auto& v = choice.variables;
  auto mult = [&](int edge) {
    const int j = p->edge_param[edge];
    return 1 + (j >= 0 ? v[j] : 0);
  };
  long long faces = 0;
  for (const auto& fe : p->face_edges) faces += mult(fe[0]) * mult(fe[1]);
  // Padding: one p_i x core_i grid per side and a p_{i-1} x p_i block at each corner.
  const int n = p->num_sides;
  std::vector<long long> pad(n, 0), core(p->constant.begin(), p->constant.end());
  for (int j = 0; j < p->num_params; ++j) {
    if (p->padding_side[j] >= 0) {
      pad[p->padding_side[j]] += v[j];
    } else {
      for (int s = 0; s < n; ++s) core[s] += v[j] * p->columns[j][s];
    }
  }
  for (int i = 0; i < n; ++i) faces += pad[i] * core[i] + pad[(i + n - 1) % n] * pad[i];
  return faces;
}

namespace {

// The arrangement of a decomposition's chords inside the N-gon as a planar graph: vertices
// (the boundary, then each chord's interior vertices), edges (boundary edge p is p -> p+1;
// chord c's edge t runs from its vertex t to t+1), half-edge h = 2 e + d running u -> v for
// d = 0 and v -> u for d = 1, and the rotation system (the counter-clockwise list of outgoing
// half-edges per vertex). trace_layout runs its phases in order; each reports the first
// inconsistency it meets.
class ChordArrangement {
 public:
  ChordArrangement(const std::vector<int>& sides, const std::vector<LayoutChord>& chords)
      : chords_(chords), nc_(static_cast<int>(chords.size())) {
    for (int l : sides) {
      corner_pos_.push_back(total_);
      total_ += l;
    }
    is_corner_.assign(total_, 0);
    for (int c : corner_pos_) is_corner_[c] = 1;
  }

  // Edge counts and ends in range, no chord from a vertex to itself.
  std::optional<Error> check_values(const Limits& limits) {
    if (nc_ > kMaxChords) {
      return make_error(ErrorCode::kInvalidField,
                        "layout.chords: at most " + std::to_string(kMaxChords) + " chords",
                        "layout.chords");
    }
    const long long max_edges = 4 * std::max<long long>(1, limits.max_total);
    long long chord_edges = 0;
    for (int c = 0; c < nc_; ++c) {
      if (chords_[c].edges < 1 || chords_[c].edges > max_edges) {
        return chord_error(c, "edges must be between 1 and " + std::to_string(max_edges), ".edges");
      }
      chord_edges += chords_[c].edges;
    }
    if (chord_edges > 4 * max_edges) {
      return make_error(ErrorCode::kTooLarge, "layout.chords: the chords hold too many edges",
                        "layout.chords");
    }
    for (int c = 0; c < nc_; ++c) {
      for (bool from : {true, false}) {
        if (auto err = check_end(c, from)) return err;
      }
    }
    base_.assign(nc_ + 1, total_);
    for (int c = 0; c < nc_; ++c) base_[c + 1] = base_[c] + chords_[c].edges - 1;
    num_nodes_ = base_[nc_];
    for (int c = 0; c < nc_; ++c) {
      if (end_node(chords_[c].from) == end_node(chords_[c].to)) {
        return chord_error(c, "starts and ends at the same vertex");
      }
    }
    return std::nullopt;
  }

  // The edges and the rotation at every vertex: at a boundary vertex the chords lie between the
  // next and the previous boundary edge (ordered by where they land), at a chord vertex the
  // attachments lie left or right of the chord.
  std::optional<Error> build_rotations() {
    edges_.reserve(static_cast<size_t>(num_nodes_) + total_);
    for (int p = 0; p < total_; ++p) edges_.push_back({p, (p + 1) % total_, -1});
    first_edge_.resize(nc_);
    for (int c = 0; c < nc_; ++c) {
      first_edge_[c] = static_cast<int>(edges_.size());
      for (int t = 0; t < chords_[c].edges; ++t)
        edges_.push_back({node_of(c, t), node_of(c, t + 1), c});
    }
    rot_.assign(num_nodes_, {});
    std::vector<std::vector<AtBoundary>> at_boundary(total_);
    std::vector<std::array<int, 2>> attached(num_nodes_, {-1, -1});  // left, right
    if (auto err = collect_ends(at_boundary, attached)) return err;
    for (int p = 0; p < total_; ++p) {
      if (auto err = order_at_boundary(p, at_boundary[p])) return err;
      rot_[p].push_back(2 * p);  // to p+1
      for (const auto& a : at_boundary[p]) rot_[p].push_back(a.half);
      rot_[p].push_back(2 * ((p + total_ - 1) % total_) + 1);  // to p-1
    }
    for (int c = 0; c < nc_; ++c) {
      for (int t = 1; t < chords_[c].edges; ++t) {
        const int v = base_[c] + t - 1;
        auto& r = rot_[v];
        r.push_back(2 * (first_edge_[c] + t));  // forward
        if (attached[v][0] >= 0) r.push_back(attached[v][0]);
        r.push_back(2 * (first_edge_[c] + t - 1) + 1);  // backward
        if (attached[v][1] >= 0) r.push_back(attached[v][1]);
      }
    }
    return std::nullopt;
  }

  // The faces of the rotation system (next(u -> v) leaves v just clockwise of v -> u); the
  // arrangement must subdivide the disk: Euler's formula, the outer face is the boundary.
  std::optional<Error> trace_faces() {
    const int num_half = 2 * static_cast<int>(edges_.size());
    std::vector<int> pos_in_rot(num_half, -1);
    for (int v = 0; v < num_nodes_; ++v) {
      for (size_t k = 0; k < rot_[v].size(); ++k) pos_in_rot[rot_[v][k]] = static_cast<int>(k);
    }
    auto next = [&](int h) {
      const int r = h ^ 1;
      const int v = tail(r);
      const int deg = static_cast<int>(rot_[v].size());
      return rot_[v][(pos_in_rot[r] + deg - 1) % deg];
    };
    std::vector<int> face_of(num_half, -1);
    for (int h0 = 0; h0 < num_half; ++h0) {
      if (face_of[h0] >= 0) continue;
      std::vector<int> cycle;
      for (int h = h0; face_of[h] < 0; h = next(h)) {
        face_of[h] = static_cast<int>(faces_.size());
        cycle.push_back(h);
      }
      faces_.push_back(std::move(cycle));
    }
    const long long euler = static_cast<long long>(num_nodes_) -
                            static_cast<long long>(edges_.size()) +
                            static_cast<long long>(faces_.size());
    outer_ = face_of[1];  // 1 -> 0, the boundary walked clockwise
    bool outer_ok = euler == 2 && static_cast<int>(faces_[outer_].size()) == total_;
    for (int h : faces_[outer_]) outer_ok = outer_ok && h % 2 == 1 && h / 2 < total_;
    if (!outer_ok) {
      return make_error(ErrorCode::kInvalidField,
                        "layout.chords: the chords cross without a shared vertex or attach "
                        "inconsistently, so they do not cut the patch into parts",
                        "layout.chords");
    }
    return std::nullopt;
  }

  // Every inner face as a part (its sides between corners, 2 to 6 of them, an even total), in
  // the canonical order: by (start corner, next corner), each started at its smallest corner.
  Result<LayoutParts> parts() const {
    LayoutParts out;
    out.num_vertices = num_nodes_;
    std::vector<int> seen(num_nodes_, -1);
    for (int f = 0; f < static_cast<int>(faces_.size()); ++f) {
      if (f == outer_) continue;
      auto part = face_part(f, seen);
      if (!part) return part.error();
      out.parts.push_back(std::move(*part));
    }
    std::sort(out.parts.begin(), out.parts.end(),
              [](const LayoutParts::Part& a, const LayoutParts::Part& b) {
                return std::make_pair(a.boundary[0].front(), a.boundary[1].front()) <
                       std::make_pair(b.boundary[0].front(), b.boundary[1].front());
              });
    return out;
  }

 private:
  struct Edge {
    int u, v, chord;
  };
  struct AtBoundary {
    int key, half, chord;
  };

  std::optional<Error> check_end(int c, bool from) const {
    const ChordEnd& e = from ? chords_[c].from : chords_[c].to;
    if (e.kind == ChordEnd::Kind::kBoundary) {
      if (e.vertex < 0 || e.vertex >= total_) {
        return chord_error(c, "boundary vertex must be between 0 and " + std::to_string(total_ - 1),
                           end_name(from));
      }
      return std::nullopt;
    }
    if (e.chord < 0 || e.chord >= nc_ || e.chord == c) {
      return chord_error(c, "must land on another chord of the layout", end_name(from));
    }
    if (e.at < 1 || e.at >= chords_[e.chord].edges) {
      return chord_error(c,
                         "must land on an interior vertex of chord " + std::to_string(e.chord) +
                             " (1.." + std::to_string(chords_[e.chord].edges - 1) + ")",
                         end_name(from));
    }
    return std::nullopt;
  }

  int end_node(const ChordEnd& e) const {
    return e.kind == ChordEnd::Kind::kBoundary ? e.vertex : base_[e.chord] + e.at - 1;
  }
  int node_of(int c, int t) const {
    if (t == 0) return end_node(chords_[c].from);
    if (t == chords_[c].edges) return end_node(chords_[c].to);
    return base_[c] + t - 1;
  }
  int out_from_end(int c, bool from) const {
    return from ? 2 * first_edge_[c] : 2 * (first_edge_[c] + chords_[c].edges - 1) + 1;
  }
  int tail(int h) const { return h % 2 == 0 ? edges_[h / 2].u : edges_[h / 2].v; }

  // Each chord end: at a boundary vertex into `at_boundary`, on a chord into its side's slot.
  std::optional<Error> collect_ends(std::vector<std::vector<AtBoundary>>& at_boundary,
                                    std::vector<std::array<int, 2>>& attached) const {
    for (int c = 0; c < nc_; ++c) {
      for (bool from : {true, false}) {
        const ChordEnd& e = from ? chords_[c].from : chords_[c].to;
        const int h = out_from_end(c, from);
        if (e.kind == ChordEnd::Kind::kBoundary) {
          at_boundary[e.vertex].push_back({0, h, c});
          continue;
        }
        int& slot = attached[end_node(e)][e.left ? 0 : 1];
        if (slot >= 0) {
          return chord_error(c,
                             "another chord already leaves vertex " + std::to_string(e.at) +
                                 " of chord " + std::to_string(e.chord) + " on that side",
                             end_name(from));
        }
        slot = h;
      }
    }
    return std::nullopt;
  }

  // Chords sharing boundary vertex p: boundary to boundary only, ordered by where they land
  // (the nearest counter-clockwise first), never two between the same vertices.
  std::optional<Error> order_at_boundary(int p, std::vector<AtBoundary>& list) const {
    if (list.size() <= 1) return std::nullopt;
    for (auto& a : list) {
      const ChordEnd& other =
          (a.half == out_from_end(a.chord, true)) ? chords_[a.chord].to : chords_[a.chord].from;
      if (other.kind != ChordEnd::Kind::kBoundary) {
        return chord_error(a.chord, "shares boundary vertex " + std::to_string(p) +
                                        " with another chord; only chords that run boundary "
                                        "to boundary may share a vertex");
      }
      a.key = ((other.vertex - p) % total_ + total_) % total_;
    }
    std::sort(list.begin(), list.end(),
              [](const AtBoundary& a, const AtBoundary& b) { return a.key < b.key; });
    for (size_t k = 1; k < list.size(); ++k) {
      if (list[k].key == list[k - 1].key) {
        return chord_error(list[k].chord,
                           "runs between the same two boundary vertices as another chord");
      }
    }
    return std::nullopt;
  }

  // Face f as a part, started at its corner with the smallest vertex id. A corner sits at the
  // tail of a half-edge unless the previous and this edge continue one side or one chord.
  Result<LayoutParts::Part> face_part(int f, std::vector<int>& seen) const {
    const auto& cycle = faces_[f];
    const int len = static_cast<int>(cycle.size());
    for (int h : cycle) {
      const int v = tail(h);
      if (seen[v] == f) {
        return make_error(ErrorCode::kInvalidField,
                          "layout.chords: a part touches itself at vertex " + std::to_string(v),
                          "layout.chords");
      }
      seen[v] = f;
    }
    std::vector<int> corner_at;  // indices k of cycle[k] whose tail is a corner
    for (int k = 0; k < len; ++k) {
      const Edge& a = edges_[cycle[(k + len - 1) % len] / 2];
      const Edge& b = edges_[cycle[k] / 2];
      const int v = tail(cycle[k]);
      const bool straight = (a.chord < 0 && b.chord < 0 && !is_corner_[v]) ||
                            (a.chord >= 0 && a.chord == b.chord && v >= total_);
      if (!straight) corner_at.push_back(k);
    }
    const int m = static_cast<int>(corner_at.size());
    if (m < 2 || m > 6) {
      return make_error(
          ErrorCode::kInfeasibleChoice,
          "layout.chords: a part has " + std::to_string(m) + " sides (the catalogue fills 2 to 6)",
          "layout.chords");
    }
    int start = 0;
    for (int k = 1; k < m; ++k) {
      if (tail(cycle[corner_at[k]]) < tail(cycle[corner_at[start]])) start = k;
    }
    LayoutParts::Part part;
    int part_total = 0;
    for (int s = 0; s < m; ++s) {
      const int k0 = corner_at[(start + s) % m], k1 = corner_at[(start + s + 1) % m];
      std::vector<int> run;
      for (int k = k0;; k = (k + 1) % len) {
        run.push_back(tail(cycle[k]));
        if (k != k0 && k == k1) break;
      }
      part_total += static_cast<int>(run.size()) - 1;
      part.sides.push_back(static_cast<int>(run.size()) - 1);
      part.boundary.push_back(std::move(run));
      part.chord.push_back(edges_[cycle[k0] / 2].chord);
      part.forward.push_back(cycle[k0] % 2 == 0);
    }
    if (part_total % 2 != 0) {
      return make_error(ErrorCode::kInfeasibleChoice,
                        "layout.chords: a part has an odd number of boundary edges (" +
                            std::to_string(part_total) + "), which no quad mesh fills",
                        "layout.chords");
    }
    return part;
  }

  const std::vector<LayoutChord>& chords_;
  const int nc_;
  int total_ = 0;
  std::vector<int> corner_pos_;
  std::vector<char> is_corner_;
  std::vector<int> base_;  // chord c's interior vertices are base_[c] .. base_[c + 1] - 1
  int num_nodes_ = 0;
  std::vector<Edge> edges_;
  std::vector<int> first_edge_;
  std::vector<std::vector<int>> rot_;
  std::vector<std::vector<int>> faces_;
  int outer_ = -1;
};

}  // namespace

Result<LayoutParts> trace_layout(const std::vector<int>& sides,
                                 const std::vector<LayoutChord>& chords, const Limits& limits) {
  ChordArrangement arrangement(sides, chords);
  if (auto err = arrangement.check_values(limits)) return *err;
  if (auto err = arrangement.build_rotations()) return *err;
  if (auto err = arrangement.trace_faces()) return *err;
  return arrangement.parts();
}

Result<Decomposition> build_layout(const std::vector<int>& sides, const DecompositionLayout& layout,
                                   const Limits& limits, const PartChooser* chooser) {
  auto traced = trace_layout(sides, layout.chords, limits);
  if (!traced) return traced.error();
  const int num_parts = static_cast<int>(traced->parts.size());
  const bool choose = chooser && layout.parts.empty();
  if (!choose && static_cast<int>(layout.parts.size()) != num_parts) {
    return make_error(ErrorCode::kInvalidField,
                      "layout.parts must hold one choice per part: the chords cut the patch into " +
                          std::to_string(num_parts) + " parts, got " +
                          std::to_string(layout.parts.size()),
                      "layout.parts");
  }
  Decomposition out;
  out.sides = sides;
  out.layout.chords = layout.chords;
  long long faces = 0;
  const long long face_cap =
      std::max<long long>(1024, limits.max_total / 2 * (limits.max_total / 2));
  for (int i = 0; i < num_parts; ++i) {
    auto& tp = traced->parts[i];
    SubPatch part;
    part.sides = tp.sides;
    part.boundary = std::move(tp.boundary);
    if (choose) {
      std::vector<int> corners;
      for (const auto& run : part.boundary) corners.push_back(run.front());
      part.choice = (*chooser)(part.sides, corners);
    } else {
      part.choice = layout.parts[i];
    }
    const std::string prefix = "layout.parts[" + std::to_string(i) + "]";
    if (auto err = check_choice(part.sides, part.choice)) {
      Error e = rename_field(*err, prefix);
      e.message = "part " + std::to_string(i) + " (sides " + std::to_string(part.sides.size()) +
                  "): " + e.message;
      return e;
    }
    faces += pattern_face_count(static_cast<int>(part.sides.size()), part.choice);
    if (faces > face_cap) {
      return make_error(ErrorCode::kTooLarge,
                        "the layout would build more than " + std::to_string(face_cap) + " quads",
                        prefix);
    }
    out.layout.parts.push_back(part.choice);
    out.parts.push_back(std::move(part));
  }
  // Weld: every part's boundary vertices are arrangement vertices; its interior ones are new.
  int next_vertex = traced->num_vertices;
  auto& topo = out.topology;
  topo.faces.reserve(static_cast<size_t>(faces));
  for (auto& part : out.parts) {
    const int m = static_cast<int>(part.sides.size());
    const Pattern* p = find_pattern(m, part.choice.id);
    part.irregular_count = p->irregular_count();
    Topology local = build_topology(*p, part.choice.variables, part.choice.permutation);
    std::vector<int> map(local.num_vertices, -1);
    for (int s = 0; s < m; ++s) {
      const auto& ls = local.sides[s];
      const auto& gs = part.boundary[s];
      for (size_t t = 0; t < ls.size(); ++t) map[ls[t]] = gs[t];
    }
    for (auto& v : map) {
      if (v < 0) v = next_vertex++;
    }
    for (const auto& q : local.faces)
      topo.faces.push_back({map[q[0]], map[q[1]], map[q[2]], map[q[3]]});
  }
  const int n = static_cast<int>(sides.size());
  int total = 0;
  for (int i = 0; i < n; ++i) {
    topo.corners.push_back(total);
    total += sides[i];
  }
  topo.num_vertices = next_vertex;
  topo.sides.resize(n);
  for (int i = 0; i < n; ++i) {
    for (int t = 0; t <= sides[i]; ++t) topo.sides[i].push_back((topo.corners[i] + t) % total);
  }
  topo.singularities = find_singularities(topo.num_vertices, topo.faces, topo.corners, topo.sides);
  out.irregular_count = static_cast<int>(topo.singularities.size());
  // Chords as mesh vertex ids.
  std::vector<int> base(layout.chords.size() + 1, total);
  for (size_t c = 0; c < layout.chords.size(); ++c) {
    base[c + 1] = base[c] + layout.chords[c].edges - 1;
  }
  auto end_node = [&](const ChordEnd& e) {
    return e.kind == ChordEnd::Kind::kBoundary ? e.vertex : base[e.chord] + e.at - 1;
  };
  for (const auto& c : layout.chords) {
    out.chords.push_back({end_node(c.from), end_node(c.to), c.edges});
  }
  return out;
}

std::optional<Error> check_layout(const std::vector<int>& sides, const Layout& layout,
                                  const Limits& limits) {
  if (!layout.decomposed) {
    if (auto err = check_choice(sides, layout.pattern)) return rename_field(*err, "layout");
    return std::nullopt;
  }
  auto d = build_layout(sides, layout.decomposition, limits);
  if (!d) return d.error();
  return std::nullopt;
}

}  // namespace qp
