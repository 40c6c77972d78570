// Positions stage. The uniform Laplacian of the interior vertices is assembled straight from
// the quad arrays into compressed columns (each interior edge appears once per direction as a
// face halfedge), in a nested-dissection order computed from the mesh graph, and factorised
// once with a simplicial LDL^T for every coordinate that is not zero on the whole boundary.
#include "qp/core/place_vertices.h"

#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <algorithm>
#include <cmath>
#include <memory>
#include <numbers>
#include <stdexcept>
#include <string>

namespace qp {
namespace {

Vec3 lerp(const Vec3& a, const Vec3& b, double s) {
  return {a[0] + s * (b[0] - a[0]), a[1] + s * (b[1] - a[1]), a[2] + s * (b[2] - a[2])};
}

std::vector<Vec3> regular_polygon(int n) {
  std::vector<Vec3> c(n);
  for (int i = 0; i < n; ++i) {
    const double theta =
        2.0 * std::numbers::pi * i / n - std::numbers::pi / 2 - std::numbers::pi / n;
    c[i] = {std::cos(theta), std::sin(theta), 0.0};
  }
  return c;
}

std::vector<Vec3> straight_sides(const std::vector<int>& sides, const std::vector<Vec3>& corners) {
  const int n = static_cast<int>(sides.size());
  std::vector<Vec3> out;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < sides[i]; ++j)
      out.push_back(lerp(corners[i], corners[(i + 1) % n], double(j) / sides[i]));
  }
  return out;
}

std::vector<Vec3> lens(const std::vector<int>& sides) {
  std::vector<Vec3> out;
  for (int i = 0; i < 2; ++i) {
    for (int j = 0; j < sides[i]; ++j) {
      const double theta = (2.0 * j / sides[i] - 1.0) * std::numbers::pi / 3.0;
      if (i == 0) {
        out.push_back({std::sin(theta), 0.5 - std::cos(theta), 0.0});
      } else {
        out.push_back({-std::sin(theta), std::cos(theta) - 0.5, 0.0});
      }
    }
  }
  return out;
}

// The graph of the interior vertices in compressed rows: neighbours of unknown u are
// adj[start[u] .. start[u+1]), each once (in an all-quad disk every outgoing halfedge of an
// interior vertex leads to a different neighbour).
struct Graph {
  std::vector<int> start;
  std::vector<int> adj;
  std::vector<int> degree;  ///< all edges, boundary neighbours included (the diagonal)
};

// Nested dissection by breadth-first level structures (George's automatic nested dissection):
// a part is split by the middle level of a BFS from a pseudo-peripheral vertex, the two halves
// are numbered first and the separator last. On the grid blocks of our meshes this keeps the
// Cholesky fill near n log n without a general-purpose ordering pass.
class NestedDissection {
 public:
  /// `part`, `level` and `order` are caller-owned buffers (reused across calls).
  NestedDissection(const Graph& g, std::vector<int>& part, std::vector<int>& level,
                   std::vector<int>& order)
      : g_(g), n_(static_cast<int>(g.degree.size())), part_(part), level_(level), order_(order) {
    part_.assign(n_, 0);
    level_.assign(n_, -1);
    order_.assign(n_, -1);
  }

  /// Fills `order` with the new index of every unknown.
  void run() {
    std::vector<int> all(n_);
    for (int u = 0; u < n_; ++u) all[u] = u;
    dissect(all, 0);
  }

 private:
  static constexpr int kLeafSize = 48;

  // BFS within the vertices with part_ == id; returns the vertices in visiting order and
  // fills level_.
  std::vector<int> bfs(int root, int id, std::vector<int>& level_sizes) {
    std::vector<int> queue{root};
    level_sizes.assign(1, 1);
    level_[root] = 0;
    for (size_t h = 0; h < queue.size(); ++h) {
      const int u = queue[h];
      for (int k = g_.start[u]; k < g_.start[u + 1]; ++k) {
        const int w = g_.adj[k];
        if (part_[w] != id || level_[w] >= 0) continue;
        level_[w] = level_[u] + 1;
        if (level_[w] >= static_cast<int>(level_sizes.size())) level_sizes.push_back(0);
        ++level_sizes[level_[w]];
        queue.push_back(w);
      }
    }
    return queue;
  }

  void clear_levels(const std::vector<int>& vs) {
    for (int v : vs) level_[v] = -1;
  }

  // `hint` >= 0: a vertex of `vs` already known to be peripheral (an end of the parent's
  // separator front), used as the BFS root directly.
  void dissect(std::vector<int> vs, int depth, int hint = -1) {
    if (static_cast<int>(vs.size()) <= kLeafSize || depth > 40) {
      for (int v : vs) order_[v] = next_++;
      return;
    }
    const int id = ++next_id_;
    for (int v : vs) part_[v] = id;
    std::vector<int> sizes;
    std::vector<int> reached;
    if (hint >= 0) {
      reached = bfs(hint, id, sizes);
    } else {
      // Pseudo-peripheral root: the last vertex a BFS from anywhere reaches.
      reached = bfs(vs.front(), id, sizes);
      const int far = reached.back();
      clear_levels(reached);
      reached = bfs(far, id, sizes);
    }
    if (reached.size() < vs.size()) {
      // Several components: each is dissected on its own.
      std::vector<int> rest;
      for (int v : vs) {
        if (level_[v] < 0) rest.push_back(v);
      }
      clear_levels(reached);
      dissect(std::move(reached), depth + 1);
      dissect(std::move(rest), depth + 1);
      return;
    }
    // The separator: the smallest level among those where the running count lies between
    // 35% and 65% (balanced halves, short cut).
    int cut = -1;
    {
      const long long total = static_cast<long long>(reached.size());
      long long acc = 0;
      for (int l = 0; l < static_cast<int>(sizes.size()); ++l) {
        const long long before = acc;
        acc += sizes[l];
        const bool balanced = 100 * before <= 65 * total && 100 * acc >= 35 * total;
        if (balanced && (cut < 0 || sizes[l] < sizes[cut])) cut = l;
      }
    }
    if (cut <= 0 || cut + 1 >= static_cast<int>(sizes.size())) {
      clear_levels(reached);
      for (int v : reached) order_[v] = next_++;
      return;
    }
    std::vector<int> low, high, separator;
    // Roots for the halves: the last vertex the BFS reached on either side next to the
    // separator, an end of the front (this saves a BFS per part; checked by instruction
    // counts to cost less overall than a fresh pseudo-peripheral search).
    int low_hint = -1, high_hint = -1;
    for (int v : reached) {
      const int l = level_[v];
      (l < cut ? low : l > cut ? high : separator).push_back(v);
      if (l == cut - 1) low_hint = v;
      if (l == cut + 1) high_hint = v;
    }
    clear_levels(reached);
    dissect(std::move(low), depth + 1, low_hint);
    dissect(std::move(high), depth + 1, high_hint);
    for (int v : separator) order_[v] = next_++;
  }

  const Graph& g_;
  int n_;
  std::vector<int>& part_;
  std::vector<int>& level_;
  std::vector<int>& order_;
  int next_ = 0;
  int next_id_ = 0;
};

using LaplacianSolver =
    Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>, Eigen::Upper, Eigen::NaturalOrdering<int>>;

// Buffers of one solve, kept per thread: large patches otherwise spend much of their time
// faulting in freshly allocated pages. Dropped after a solve above kKeepUnknowns so a rare
// huge patch does not pin its memory.
struct Workspace {
  static constexpr int kKeepUnknowns = 40000;
  std::vector<int> unknown, fill, part, level, order, inverse;
  Graph graph;
  std::vector<double> rhs, permuted_rhs, x;
  Eigen::SparseMatrix<double> lap;
  LaplacianSolver solver;
};

}  // namespace

Result<std::vector<Vec3>> boundary_positions(const std::vector<int>& sides,
                                             const BoundarySpec& spec) {
  const int n = static_cast<int>(sides.size());
  long long total = 0;
  for (int l : sides) total += l;
  for (const auto& p : spec.points) {
    for (double c : p) {
      if (!std::isfinite(c))
        return make_error(ErrorCode::kInvalidField, "boundary coordinates must be finite numbers",
                          "boundary");
    }
  }
  switch (spec.kind) {
    case BoundarySpec::Kind::kDefault:
      return n == 2 ? lens(sides) : straight_sides(sides, regular_polygon(n));
    case BoundarySpec::Kind::kCorners:
      if (static_cast<int>(spec.points.size()) != n) {
        return make_error(
            ErrorCode::kInvalidField,
            "boundary.corners needs exactly " + std::to_string(n) + " points (one per corner)",
            "boundary.corners");
      }
      return straight_sides(sides, spec.points);
    case BoundarySpec::Kind::kPoints:
      if (static_cast<long long>(spec.points.size()) != total) {
        return make_error(ErrorCode::kInvalidField,
                          "boundary.points needs exactly " + std::to_string(total) +
                              " points (every boundary vertex, in order from corner 0)",
                          "boundary.points");
      }
      return spec.points;
  }
  return make_error(ErrorCode::kInvalidField, "unknown boundary kind", "boundary");
}

std::vector<Vec3> place_vertices(const Topology& topology, const std::vector<Vec3>& boundary) {
  thread_local std::unique_ptr<Workspace> held;
  if (!held) held = std::make_unique<Workspace>();
  Workspace& ws = *held;
  const int nv = topology.num_vertices;
  std::vector<Vec3> pos(nv, Vec3{0, 0, 0});
  // unknown[v] = index among interior vertices, or -1 for boundary vertices.
  std::vector<int>& unknown = ws.unknown;
  unknown.assign(nv, 0);
  size_t b = 0;
  for (const auto& side : topology.sides) {
    for (size_t k = 0; k + 1 < side.size(); ++k) {
      pos[side[k]] = boundary[b++];
      unknown[side[k]] = -1;
    }
  }
  int m = 0;
  for (int v = 0; v < nv; ++v) {
    if (unknown[v] == 0) unknown[v] = m++;
  }
  if (m == 0) return pos;

  // Coordinates that vanish on the whole boundary vanish inside too (harmonic with zero data).
  std::array<bool, 3> used{false, false, false};
  for (const auto& p : boundary) {
    for (int d = 0; d < 3; ++d) used[d] = used[d] || p[d] != 0.0;
  }
  std::array<int, 3> dims{};
  int k = 0;
  for (int d = 0; d < 3; ++d) {
    if (used[d]) dims[k++] = d;
  }
  if (k == 0) return pos;

  // Graph and right-hand side (column-major, m x k) from the halfedges leaving interior
  // vertices.
  Graph& g = ws.graph;
  g.degree.assign(m, 0);
  g.start.assign(m + 1, 0);
  for (const auto& q : topology.faces) {
    for (int e = 0; e < 4; ++e) {
      const int ia = unknown[q[e]];
      if (ia < 0) continue;
      ++g.degree[ia];
      if (unknown[q[(e + 1) % 4]] >= 0) ++g.start[ia + 1];
    }
  }
  for (int u = 0; u < m; ++u) g.start[u + 1] += g.start[u];
  g.adj.resize(g.start[m]);
  ws.fill.assign(g.start.begin(), g.start.end() - 1);
  ws.rhs.assign(static_cast<size_t>(m) * k, 0.0);
  for (const auto& q : topology.faces) {
    for (int e = 0; e < 4; ++e) {
      const int ia = unknown[q[e]];
      if (ia < 0) continue;
      const int c = q[(e + 1) % 4];
      const int ic = unknown[c];
      if (ic >= 0) {
        g.adj[ws.fill[ia]++] = ic;
      } else {
        for (int d = 0; d < k; ++d) ws.rhs[static_cast<size_t>(d) * m + ia] += pos[c][dims[d]];
      }
    }
  }

  // Upper triangle in compressed columns, in nested-dissection order: column j holds the
  // neighbours numbered before j, then the diagonal (Eigen grabs this layout without a copy).
  NestedDissection(g, ws.part, ws.level, ws.order).run();
  const std::vector<int>& order = ws.order;
  ws.inverse.resize(m);
  for (int u = 0; u < m; ++u) ws.inverse[order[u]] = u;
  Eigen::SparseMatrix<double>& lap = ws.lap;
  lap.resize(m, m);
  lap.resizeNonZeros(static_cast<Eigen::Index>(g.adj.size() / 2 + m));
  int* outer = lap.outerIndexPtr();
  int* inner = lap.innerIndexPtr();
  double* value = lap.valuePtr();
  int nz = 0;
  for (int j = 0; j < m; ++j) {
    outer[j] = nz;
    const int u = ws.inverse[j];
    const int first = nz;
    for (int t = g.start[u]; t < g.start[u + 1]; ++t) {
      const int i = order[g.adj[t]];
      if (i < j) inner[nz++] = i;
    }
    std::sort(inner + first, inner + nz);
    for (int t = first; t < nz; ++t) value[t] = -1.0;
    inner[nz] = j;
    value[nz++] = g.degree[u];
  }
  outer[m] = nz;
  ws.permuted_rhs.resize(static_cast<size_t>(m) * k);
  for (int d = 0; d < k; ++d) {
    const size_t col = static_cast<size_t>(d) * m;
    for (int u = 0; u < m; ++u) ws.permuted_rhs[col + order[u]] = ws.rhs[col + u];
  }

  ws.solver.compute(lap);
  if (ws.solver.info() != Eigen::Success)
    throw std::runtime_error("Laplacian factorisation failed");
  ws.x.resize(static_cast<size_t>(m) * k);
  Eigen::Map<Eigen::MatrixXd> x(ws.x.data(), m, k);
  x = ws.solver.solve(Eigen::Map<const Eigen::MatrixXd>(ws.permuted_rhs.data(), m, k));
  for (int v = 0; v < nv; ++v) {
    const int u = unknown[v];
    if (u < 0) continue;
    for (int d = 0; d < k; ++d) pos[v][dims[d]] = x(order[u], d);
  }
  if (m > Workspace::kKeepUnknowns) held.reset();
  return pos;
}

}  // namespace qp
