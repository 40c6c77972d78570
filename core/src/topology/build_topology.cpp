// Topology stage. Uses the order-free form of polychord duplication (catalogue README 3.2):
// every base edge gets multiplicity 1 + (value of the parameter whose polychord holds it) and
// every base face becomes an m(ab) x m(bc) grid sharing edge points with its neighbours.
// Padding then attaches rows along whole sides, and the permutation maps pattern corners
// to input corners.
#include "qp/core/topology/build_topology.h"

#include <algorithm>
#include <stdexcept>

namespace qp {

std::vector<long long> pattern_side_counts(const Pattern& pattern,
                                           const std::vector<long long>& values) {
  std::vector<long long> l(pattern.constant.begin(), pattern.constant.end());
  for (int j = 0; j < pattern.num_params; ++j) {
    for (int s = 0; s < pattern.num_sides; ++s) l[s] += values[j] * pattern.columns[j][s];
  }
  return l;
}

namespace {

class TopologyBuilder {
 public:
  TopologyBuilder(const Pattern& pattern, const std::vector<long long>& values)
      : pattern_(pattern), values_(values) {}

  Topology build(int permutation) {
    const int n = pattern_.num_sides;
    next_vertex_ = static_cast<int>(pattern_.data.labels.size());
    reserve();
    subdivide_edges();
    for (size_t f = 0; f < pattern_.data.faces.size(); ++f) fill_face(static_cast<int>(f));
    collect_sides();
    for (int side = n - 1; side >= 0; --side) pad(side);
    return remap(permutation);
  }

 private:
  int multiplicity(int edge) const {
    const int param = pattern_.edge_param[edge];
    return param < 0 ? 1 : 1 + static_cast<int>(values_[param]);
  }

  void reserve() {
    // F = sum over faces m1*m2 + padding; V - F = 1 + total/2 (README 3.5).
    long long faces = 0;
    for (size_t f = 0; f < pattern_.face_edges.size(); ++f) {
      faces += static_cast<long long>(multiplicity(pattern_.face_edges[f][0])) *
               multiplicity(pattern_.face_edges[f][1]);
    }
    final_side_.clear();
    final_side_.reserve(static_cast<size_t>(pattern_.num_sides));
    long long total = 0;
    for (long long l : pattern_side_counts(pattern_, values_)) {
      total += l;
      final_side_.push_back(static_cast<size_t>(std::max(0LL, l)) + 1);
    }
    // Padding rows are bounded by the final sides; a rough upper bound is enough here.
    faces_.reserve(static_cast<size_t>(faces + total * total / 8 + 16));
  }

  // The interior points of every edge in one array: edge e's are [edge_start_[e],
  // edge_start_[e + 1]).
  void subdivide_edges() {
    const size_t ne = pattern_.edges.size();
    edge_start_.resize(ne + 1);
    edge_start_[0] = 0;
    for (size_t e = 0; e < ne; ++e)
      edge_start_[e + 1] = edge_start_[e] + multiplicity(static_cast<int>(e)) - 1;
    edge_points_.resize(edge_start_[ne]);
    for (int& v : edge_points_) v = next_vertex_++;
  }

  // The k-th point (0..m) of edge `e` counted from label `from`.
  int edge_point(int e, int from, int k) const {
    const int m = edge_start_[e + 1] - edge_start_[e] + 1;
    const int a = pattern_.edges[e][0], b = pattern_.edges[e][1];
    if (from == b) k = m - k;
    if (k == 0) return a;
    if (k == m) return b;
    return edge_points_[edge_start_[e] + k - 1];
  }

  void fill_face(int f) {
    const auto& lab = pattern_.data.faces[f];
    const auto& fe = pattern_.face_edges[f];
    const int m1 = multiplicity(fe[0]), m2 = multiplicity(fe[1]);
    if (multiplicity(fe[2]) != m1 || multiplicity(fe[3]) != m2) {
      throw std::logic_error("pattern " + pattern_.key() +
                             ": opposite edges differ in multiplicity");
    }
    // grid[i * (m2 + 1) + j] = P(i, j); i runs a->b, j runs a->d.
    grid_.assign(static_cast<size_t>(m1 + 1) * (m2 + 1), -1);
    auto at = [&](int i, int j) -> int& { return grid_[static_cast<size_t>(i) * (m2 + 1) + j]; };
    for (int i = 0; i <= m1; ++i) {
      at(i, 0) = edge_point(fe[0], lab[0], i);
      at(i, m2) = edge_point(fe[2], lab[3], i);
    }
    for (int j = 1; j < m2; ++j) {
      at(0, j) = edge_point(fe[3], lab[0], j);
      at(m1, j) = edge_point(fe[1], lab[1], j);
    }
    for (int i = 1; i < m1; ++i) {
      for (int j = 1; j < m2; ++j) at(i, j) = next_vertex_++;
    }
    for (int i = 0; i < m1; ++i) {
      for (int j = 0; j < m2; ++j)
        faces_.push_back({at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)});
    }
  }

  void collect_sides() {
    const int n = pattern_.num_sides;
    sides_.assign(n, {});
    for (int s = 0; s < n; ++s) {
      const auto& labels = pattern_.side_labels[s];
      // Each side grows to its final length (padding adds to the ends): one allocation.
      sides_[s].reserve(final_side_[s]);
      sides_[s].push_back(labels[0]);
      for (size_t k = 0; k + 1 < labels.size(); ++k) {
        const int u = labels[k], w = labels[k + 1];
        const int e = find_edge(u, w);
        const int m = multiplicity(e);
        for (int t = 1; t <= m; ++t) sides_[s].push_back(edge_point(e, u, t));
      }
    }
  }

  int find_edge(int u, int w) const {
    const int a = std::min(u, w), b = std::max(u, w);
    for (size_t e = 0; e < pattern_.edges.size(); ++e) {
      if (pattern_.edges[e][0] == a && pattern_.edges[e][1] == b) return static_cast<int>(e);
    }
    throw std::logic_error("pattern " + pattern_.key() + ": side edge missing");
  }

  void pad(int side) {
    const int n = pattern_.num_sides;
    long long rows = 0;
    for (int j = 0; j < pattern_.num_params; ++j) {
      if (pattern_.padding_side[j] == side) rows += values_[j];
    }
    const int prev = (side + n - 1) % n, next = (side + 1) % n;
    if (rows <= 0) return;
    // The new row; after each row it swaps with the side, so the replaced row's storage holds
    // the next one (no allocation per row).
    std::vector<int> t;
    t.reserve(std::max(sides_[side].size(), final_side_[side]));
    for (long long r = 0; r < rows; ++r) {
      const auto& s = sides_[side];
      t.resize(s.size());
      for (auto& v : t) v = next_vertex_++;
      for (size_t k = 0; k + 1 < s.size(); ++k) faces_.push_back({s[k + 1], s[k], t[k], t[k + 1]});
      sides_[prev].push_back(t.front());
      sides_[next].insert(sides_[next].begin(), t.back());
      std::swap(sides_[side], t);
    }
  }

  Topology remap(int permutation) {
    const int n = pattern_.num_sides;
    Topology topo;
    topo.num_vertices = next_vertex_;
    topo.sides.resize(n);
    const bool reflect = permutation >= n;
    for (int i = 0; i < n; ++i) {
      auto& out = topo.sides[permuted_side(i, permutation, n)];
      out = std::move(sides_[i]);
      if (reflect) std::reverse(out.begin(), out.end());
    }
    if (reflect) {
      for (auto& q : faces_) std::swap(q[1], q[3]);
    }
    topo.faces = std::move(faces_);
    topo.corners.resize(n);
    for (int i = 0; i < n; ++i) topo.corners[i] = topo.sides[i].front();
    topo.singularities =
        find_singularities(topo.num_vertices, topo.faces, topo.corners, topo.sides);
    return topo;
  }

  const Pattern& pattern_;
  const std::vector<long long>& values_;
  int next_vertex_ = 0;
  std::vector<int> edge_start_;
  std::vector<int> edge_points_;
  std::vector<size_t> final_side_;  // vertices of each pattern side once padded
  std::vector<int> grid_;
  std::vector<Quad> faces_;
  std::vector<std::vector<int>> sides_;
};

}  // namespace

Topology build_topology(const Pattern& pattern, const std::vector<long long>& values,
                        int permutation) {
  return TopologyBuilder(pattern, values).build(permutation);
}

std::vector<Singularity> find_singularities(int num_vertices, const std::vector<Quad>& faces,
                                            const std::vector<int>& corners,
                                            const std::vector<std::vector<int>>& sides) {
  // In an all-quad disk an interior vertex has as many edges as faces, a boundary vertex one
  // edge more. Allowance: 0 inside, +1 on a side, +2 at a corner.
  std::vector<int> valence(num_vertices, 0);
  for (const auto& q : faces) {
    for (int k = 0; k < face_size(q); ++k) ++valence[q[k]];  // also right for a triangle
  }
  for (const auto& side : sides) {
    for (size_t k = 1; k + 1 < side.size(); ++k) valence[side[k]] += 2;
  }
  for (int c : corners) valence[c] += 3;
  std::vector<Singularity> out;
  out.reserve(static_cast<size_t>(
      std::count_if(valence.begin(), valence.end(), [](int d) { return d != 4; })));
  for (int v = 0; v < num_vertices; ++v) {
    if (valence[v] != 4) out.push_back({v, valence[v]});
  }
  return out;
}

std::vector<int> canonical_key(int num_vertices, const std::vector<Quad>& faces,
                               const std::vector<int>& corners,
                               const std::vector<std::vector<int>>& sides) {
  // Halfedges grouped by their start vertex (compressed rows): finding the twin of (a, b)
  // scans the few halfedges leaving b.
  const int nf = static_cast<int>(faces.size());
  std::vector<int> start(num_vertices + 1, 0);
  for (const auto& q : faces) {
    for (int k = 0; k < face_size(q); ++k) ++start[q[k] + 1];
  }
  for (int v = 0; v < num_vertices; ++v) start[v + 1] += start[v];
  struct Half {
    int to, face, slot;
  };
  std::vector<Half> out_half(start[num_vertices]);
  std::vector<int> fill(start.begin(), start.end() - 1);
  for (int f = 0; f < nf; ++f) {
    const int size = face_size(faces[f]);
    for (int k = 0; k < size; ++k) out_half[fill[faces[f][k]]++] = {faces[f][(k + 1) % size], f, k};
  }
  auto find = [&](int a, int b) -> const Half* {
    for (int t = start[a]; t < start[a + 1]; ++t) {
      if (out_half[t].to == b) return &out_half[t];
    }
    return nullptr;
  };
  std::vector<int> label(num_vertices, -1);
  std::vector<char> seen(nf, 0);
  std::vector<int> out;
  out.reserve(faces.size() * 4 + corners.size());
  int next = 0;
  std::vector<std::pair<int, int>> queue;  // FIFO: read position `head`
  queue.reserve(faces.size());
  if (!sides.empty() && sides[0].size() >= 2 && sides[0][0] >= 0 && sides[0][0] < num_vertices) {
    if (const Half* h = find(sides[0][0], sides[0][1])) queue.emplace_back(h->face, h->slot);
  }
  for (size_t head = 0; head < queue.size(); ++head) {
    const auto [f, k] = queue[head];
    if (seen[f]) continue;
    seen[f] = 1;
    const int size = face_size(faces[f]);
    for (int t = 0; t < size; ++t) {
      const int v = faces[f][(k + t) % size];
      if (label[v] < 0) label[v] = next++;
      out.push_back(label[v]);
    }
    if (size == 3) out.push_back(-1);  // a triangle's key differs from any quad's
    for (int t = 0; t < size; ++t) {
      const int a = faces[f][(k + t) % size], b = faces[f][(k + t + 1) % size];
      const Half* twin = find(b, a);
      if (twin && !seen[twin->face]) queue.emplace_back(twin->face, twin->slot);
    }
  }
  for (int c : corners) out.push_back(c >= 0 && c < num_vertices ? label[c] : -1);
  return out;
}

}  // namespace qp
