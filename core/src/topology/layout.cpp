// Layout stage: traces the arrangement of a decomposition's chords (a planar graph given by
// its rotation system: at a boundary vertex the chords lie between the next and the previous
// boundary edge, at a chord vertex the attachments lie left or right of the chord), checks
// that it subdivides the disk (Euler's formula, the outer face is the boundary), and welds
// one catalogue mesh per face into the merged mesh.
#include "qp/core/topology/layout.h"

#include <algorithm>
#include <array>
#include <limits>
#include <string>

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

Result<LayoutParts> trace_layout(const std::vector<int>& sides,
                                 const std::vector<LayoutChord>& chords, const Limits& limits) {
  const int n = static_cast<int>(sides.size());
  int total = 0;
  std::vector<int> corner_pos(n);
  std::vector<char> is_corner;
  for (int i = 0; i < n; ++i) {
    corner_pos[i] = total;
    total += sides[i];
  }
  is_corner.assign(total, 0);
  for (int c : corner_pos) is_corner[c] = 1;
  const int nc = static_cast<int>(chords.size());
  if (nc > kMaxChords) {
    return make_error(ErrorCode::kInvalidField,
                      "layout.chords: at most " + std::to_string(kMaxChords) + " chords",
                      "layout.chords");
  }
  const long long max_edges = 4 * std::max<long long>(1, limits.max_total);
  long long chord_edges = 0;
  for (int c = 0; c < nc; ++c) {
    if (chords[c].edges < 1 || chords[c].edges > max_edges) {
      return chord_error(c, "edges must be between 1 and " + std::to_string(max_edges), ".edges");
    }
    chord_edges += chords[c].edges;
  }
  if (chord_edges > 4 * max_edges) {
    return make_error(ErrorCode::kTooLarge, "layout.chords: the chords hold too many edges",
                      "layout.chords");
  }
  for (int c = 0; c < nc; ++c) {
    for (bool from : {true, false}) {
      const ChordEnd& e = from ? chords[c].from : chords[c].to;
      if (e.kind == ChordEnd::Kind::kBoundary) {
        if (e.vertex < 0 || e.vertex >= total) {
          return chord_error(c,
                             "boundary vertex must be between 0 and " + std::to_string(total - 1),
                             end_name(from));
        }
      } else {
        if (e.chord < 0 || e.chord >= nc || e.chord == c) {
          return chord_error(c, "must land on another chord of the layout", end_name(from));
        }
        if (e.at < 1 || e.at >= chords[e.chord].edges) {
          return chord_error(c,
                             "must land on an interior vertex of chord " + std::to_string(e.chord) +
                                 " (1.." + std::to_string(chords[e.chord].edges - 1) + ")",
                             end_name(from));
        }
      }
    }
  }
  // Vertices: the boundary, then each chord's interior vertices.
  std::vector<int> base(nc + 1, total);
  for (int c = 0; c < nc; ++c) base[c + 1] = base[c] + chords[c].edges - 1;
  const int num_nodes = base[nc];
  auto end_node = [&](const ChordEnd& e) {
    return e.kind == ChordEnd::Kind::kBoundary ? e.vertex : base[e.chord] + e.at - 1;
  };
  auto node_of = [&](int c, int t) {
    if (t == 0) return end_node(chords[c].from);
    if (t == chords[c].edges) return end_node(chords[c].to);
    return base[c] + t - 1;
  };
  for (int c = 0; c < nc; ++c) {
    if (end_node(chords[c].from) == end_node(chords[c].to)) {
      return chord_error(c, "starts and ends at the same vertex");
    }
  }
  // Edges: boundary edge p is p -> p+1; chord c's edge t is its vertex t -> t+1.
  struct Edge {
    int u, v, chord;
  };
  std::vector<Edge> edges;
  edges.reserve(total + chord_edges);
  for (int p = 0; p < total; ++p) edges.push_back({p, (p + 1) % total, -1});
  std::vector<int> first_edge(nc);
  for (int c = 0; c < nc; ++c) {
    first_edge[c] = static_cast<int>(edges.size());
    for (int t = 0; t < chords[c].edges; ++t)
      edges.push_back({node_of(c, t), node_of(c, t + 1), c});
  }
  // Half-edge h = 2 e + d runs u -> v for d = 0 and v -> u for d = 1.
  auto out_from_end = [&](int c, bool from) {
    return from ? 2 * first_edge[c] : 2 * (first_edge[c] + chords[c].edges - 1) + 1;
  };
  // Rotation (counter-clockwise list of outgoing half-edges) per vertex.
  std::vector<std::vector<int>> rot(num_nodes);
  struct AtBoundary {
    int key, half, chord;
  };
  std::vector<std::vector<AtBoundary>> at_boundary(total);
  std::vector<std::array<int, 2>> attached(num_nodes, {-1, -1});  // left, right
  for (int c = 0; c < nc; ++c) {
    for (bool from : {true, false}) {
      const ChordEnd& e = from ? chords[c].from : chords[c].to;
      const int h = out_from_end(c, from);
      if (e.kind == ChordEnd::Kind::kBoundary) {
        at_boundary[e.vertex].push_back({0, h, c});
      } else {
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
  }
  for (int p = 0; p < total; ++p) {
    auto& list = at_boundary[p];
    if (list.size() > 1) {
      // Chords sharing a boundary vertex: boundary to boundary only, ordered by where they
      // land (the nearest counter-clockwise first).
      for (auto& a : list) {
        const ChordEnd& other =
            (a.half == out_from_end(a.chord, true)) ? chords[a.chord].to : chords[a.chord].from;
        if (other.kind != ChordEnd::Kind::kBoundary) {
          return chord_error(a.chord, "shares boundary vertex " + std::to_string(p) +
                                          " with another chord; only chords that run boundary "
                                          "to boundary may share a vertex");
        }
        a.key = ((other.vertex - p) % total + total) % total;
      }
      std::sort(list.begin(), list.end(),
                [](const AtBoundary& a, const AtBoundary& b) { return a.key < b.key; });
      for (size_t k = 1; k < list.size(); ++k) {
        if (list[k].key == list[k - 1].key) {
          return chord_error(list[k].chord,
                             "runs between the same two boundary vertices as another chord");
        }
      }
    }
    rot[p].push_back(2 * p);  // to p+1
    for (const auto& a : list) rot[p].push_back(a.half);
    rot[p].push_back(2 * ((p + total - 1) % total) + 1);  // to p-1
  }
  for (int c = 0; c < nc; ++c) {
    for (int t = 1; t < chords[c].edges; ++t) {
      const int v = base[c] + t - 1;
      auto& r = rot[v];
      r.push_back(2 * (first_edge[c] + t));  // forward
      if (attached[v][0] >= 0) r.push_back(attached[v][0]);
      r.push_back(2 * (first_edge[c] + t - 1) + 1);  // backward
      if (attached[v][1] >= 0) r.push_back(attached[v][1]);
    }
  }
  // Faces: next(u -> v) leaves v just clockwise of v -> u.
  const int num_half = 2 * static_cast<int>(edges.size());
  std::vector<int> pos_in_rot(num_half, -1);
  auto tail = [&](int h) { return h % 2 == 0 ? edges[h / 2].u : edges[h / 2].v; };
  for (int v = 0; v < num_nodes; ++v) {
    for (size_t k = 0; k < rot[v].size(); ++k) pos_in_rot[rot[v][k]] = static_cast<int>(k);
  }
  auto next = [&](int h) {
    const int r = h ^ 1;
    const int v = tail(r);
    const int deg = static_cast<int>(rot[v].size());
    return rot[v][(pos_in_rot[r] + deg - 1) % deg];
  };
  std::vector<int> face_of(num_half, -1);
  std::vector<std::vector<int>> faces;
  for (int h0 = 0; h0 < num_half; ++h0) {
    if (face_of[h0] >= 0) continue;
    std::vector<int> cycle;
    for (int h = h0; face_of[h] < 0; h = next(h)) {
      face_of[h] = static_cast<int>(faces.size());
      cycle.push_back(h);
    }
    faces.push_back(std::move(cycle));
  }
  const long long euler = static_cast<long long>(num_nodes) - static_cast<long long>(edges.size()) +
                          static_cast<long long>(faces.size());
  const int outer = face_of[1];  // 1 -> 0, the boundary walked clockwise
  bool outer_ok = euler == 2 && static_cast<int>(faces[outer].size()) == total;
  for (int h : faces[outer]) outer_ok = outer_ok && h % 2 == 1 && h / 2 < total;
  if (!outer_ok) {
    return make_error(ErrorCode::kInvalidField,
                      "layout.chords: the chords cross without a shared vertex or attach "
                      "inconsistently, so they do not cut the patch into parts",
                      "layout.chords");
  }
  struct Traced {
    std::vector<int> corners;                // vertex ids, counter-clockwise
    std::vector<std::vector<int>> boundary;  // per side
    std::vector<int> chord;
    std::vector<char> forward;
  };
  std::vector<Traced> traced;
  std::vector<int> seen(num_nodes, -1);
  for (int f = 0; f < static_cast<int>(faces.size()); ++f) {
    if (f == outer) continue;
    const auto& cycle = faces[f];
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
    // Corner at tail(h) unless the previous and this edge continue one side or one chord.
    std::vector<int> corner_at;  // indices k of cycle[k] whose tail is a corner
    for (int k = 0; k < len; ++k) {
      const int h = cycle[k], prev = cycle[(k + len - 1) % len];
      const Edge& a = edges[prev / 2];
      const Edge& b = edges[h / 2];
      const int v = tail(h);
      const bool straight = (a.chord < 0 && b.chord < 0 && !is_corner[v]) ||
                            (a.chord >= 0 && a.chord == b.chord && v >= total);
      if (!straight) corner_at.push_back(k);
    }
    const int m = static_cast<int>(corner_at.size());
    if (m < 2 || m > 6) {
      return make_error(
          ErrorCode::kInfeasibleChoice,
          "layout.chords: a part has " + std::to_string(m) + " sides (the catalogue fills 2 to 6)",
          "layout.chords");
    }
    // Start at the corner with the smallest vertex id.
    int start = 0;
    for (int k = 1; k < m; ++k) {
      if (tail(cycle[corner_at[k]]) < tail(cycle[corner_at[start]])) start = k;
    }
    Traced t;
    int part_total = 0;
    for (int s = 0; s < m; ++s) {
      const int k0 = corner_at[(start + s) % m], k1 = corner_at[(start + s + 1) % m];
      t.corners.push_back(tail(cycle[k0]));
      std::vector<int> run;
      for (int k = k0;; k = (k + 1) % len) {
        run.push_back(tail(cycle[k]));
        if (k != k0 && k == k1) break;
      }
      part_total += static_cast<int>(run.size()) - 1;
      t.boundary.push_back(std::move(run));
      t.chord.push_back(edges[cycle[k0] / 2].chord);
      t.forward.push_back(cycle[k0] % 2 == 0);
    }
    if (part_total % 2 != 0) {
      return make_error(ErrorCode::kInfeasibleChoice,
                        "layout.chords: a part has an odd number of boundary edges (" +
                            std::to_string(part_total) + "), which no quad mesh fills",
                        "layout.chords");
    }
    traced.push_back(std::move(t));
  }
  std::sort(traced.begin(), traced.end(), [](const Traced& a, const Traced& b) {
    return std::make_pair(a.corners[0], a.corners[1]) < std::make_pair(b.corners[0], b.corners[1]);
  });
  LayoutParts out;
  out.num_vertices = num_nodes;
  for (auto& t : traced) {
    LayoutParts::Part part;
    for (const auto& run : t.boundary) part.sides.push_back(static_cast<int>(run.size()) - 1);
    part.boundary = std::move(t.boundary);
    part.chord = std::move(t.chord);
    part.forward = std::move(t.forward);
    out.parts.push_back(std::move(part));
  }
  return out;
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
