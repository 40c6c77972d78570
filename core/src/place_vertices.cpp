// Positions stage. The graph of the uniform Laplacian of the interior vertices is read straight
// from the quad arrays (each interior edge appears once per direction as a face halfedge) and
// factorised once by a multifrontal Cholesky over a nested dissection (frontal_cholesky.h),
// then solved for every coordinate that is not zero on the whole boundary.
#include "qp/core/place_vertices.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <mutex>
#include <numbers>
#include <stdexcept>
#include <string>

#include "frontal_cholesky.h"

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

// Buffers of one solve. Freshly allocated pages cost about as much as the factorisation on
// this kind of VM, so a few workspaces are kept in a process-wide pool and reused by whichever
// thread solves next; the pool is bounded (the server runs many HTTP threads but computes on
// a few at once), and a workspace that served a huge patch is dropped, not kept.
struct Workspace {
  std::vector<int> unknown, fill;
  detail::LaplacianGraph graph;
  std::vector<double> rhs;
  detail::FrontalCholesky solver;
};

class WorkspacePool {
 public:
  static constexpr size_t kMaxKept = 4;
  static constexpr int kKeepUnknowns = 16384;  // a 128 x 128 grid: a few MB of factor

  std::unique_ptr<Workspace> acquire() {
    {
      std::lock_guard lock(mu_);
      if (!free_.empty()) {
        auto ws = std::move(free_.back());
        free_.pop_back();
        return ws;
      }
    }
    return std::make_unique<Workspace>();
  }
  void release(std::unique_ptr<Workspace> ws) {
    if (ws->solver.size() > kKeepUnknowns) return;
    std::lock_guard lock(mu_);
    if (free_.size() < kMaxKept) free_.push_back(std::move(ws));
  }

 private:
  std::mutex mu_;
  std::vector<std::unique_ptr<Workspace>> free_;
};

// A workspace for the duration of one call, back to the pool on every exit path.
class Lease {
 public:
  Lease() : ws_(pool().acquire()) {}
  ~Lease() { pool().release(std::move(ws_)); }
  Lease(const Lease&) = delete;
  Lease& operator=(const Lease&) = delete;
  Workspace& operator*() { return *ws_; }

 private:
  static WorkspacePool& pool() {
    static WorkspacePool p;
    return p;
  }
  std::unique_ptr<Workspace> ws_;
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

std::vector<Vec3> place_vertices(const Topology& topology, const std::vector<Vec3>& boundary,
                                 int threads) {
  Lease lease;
  Workspace& ws = *lease;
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
  // vertices: the diagonal counts every edge, boundary neighbours move to the right.
  detail::LaplacianGraph& g = ws.graph;
  g.diagonal.assign(m, 0.0);
  g.start.assign(m + 1, 0);
  for (const auto& q : topology.faces) {
    for (int e = 0; e < 4; ++e) {
      const int ia = unknown[q[e]];
      if (ia < 0) continue;
      g.diagonal[ia] += 1.0;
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

  ws.solver.set_threads(threads);
  ws.solver.factorize_and_solve(g, ws.rhs.data(), k);
  for (int v = 0; v < nv; ++v) {
    const int u = unknown[v];
    if (u < 0) continue;
    for (int d = 0; d < k; ++d) pos[v][dims[d]] = ws.rhs[static_cast<size_t>(d) * m + u];
  }
  return pos;
}

}  // namespace qp
