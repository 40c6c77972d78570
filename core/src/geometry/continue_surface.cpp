// Surface continuation stage: heights of the interior from a thin-plate energy with the loop
// and the ring (through ghosts at the fill's own spacing) as constraints. See the header.
#include "qp/core/geometry/continue_surface.h"

#include <Eigen/Sparse>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "geometry/frontal_cholesky.h"
#include "geometry/vec3_ops.h"

namespace qp {
namespace {

using vec3::cross;
using vec3::dot;
using vec3::norm;
using vec3::sub;

bool normalise(Vec3& v) {
  const double l = norm(v);
  if (!(l > 1e-300) || !std::isfinite(l)) return false;
  for (double& c : v) c /= l;
  return true;
}

using vec3::newell;

struct Planar {
  double x = 0, y = 0;
};

// One neighbour in a Laplacian stencil: its place in the plane and either an unknown (index
// >= 0) or a fixed height.
struct Stencil {
  Planar at;
  int unknown = -1;
  double height = 0;
};

// Scratch of `weights`, reused from vertex to vertex.
struct WeightScratch {
  std::vector<double> angle, radius, gap, mvc;
  std::vector<size_t> order;
};

// Normalised Laplacian weights of `centre` over `nb` into `w` (same order): mean value
// coordinates when the neighbours surround the centre (every angular gap below pi), else
// uniform.
void weights(const Planar& centre, const std::vector<Stencil>& nb, WeightScratch& s,
             std::vector<double>& w) {
  const size_t k = nb.size();
  w.assign(k, 1.0 / static_cast<double>(k));
  if (k < 3) return;
  s.angle.resize(k);
  s.radius.resize(k);
  s.order.resize(k);
  s.gap.resize(k);  // gap[t]: from order[t] counter-clockwise to order[t + 1]
  s.mvc.resize(k);
  for (size_t j = 0; j < k; ++j) {
    const double dx = nb[j].at.x - centre.x, dy = nb[j].at.y - centre.y;
    s.radius[j] = std::hypot(dx, dy);
    if (!(s.radius[j] > 1e-300)) return;
    s.angle[j] = std::atan2(dy, dx);
    s.order[j] = j;
  }
  std::sort(s.order.begin(), s.order.end(),
            [&](size_t a, size_t b) { return s.angle[a] < s.angle[b]; });
  for (size_t t = 0; t < k; ++t) {
    double g = s.angle[s.order[(t + 1) % k]] - s.angle[s.order[t]];
    if (t + 1 == k) g += 2 * std::numbers::pi;
    if (!(g < std::numbers::pi - 1e-9) || !(g > 1e-12)) return;
    s.gap[t] = g;
  }
  double total = 0;
  for (size_t t = 0; t < k; ++t) {
    const size_t j = s.order[t];
    s.mvc[j] = (std::tan(s.gap[(t + k - 1) % k] / 2) + std::tan(s.gap[t] / 2)) / s.radius[j];
    total += s.mvc[j];
  }
  if (!(total > 0) || !std::isfinite(total)) return;
  for (size_t j = 0; j < k; ++j) w[j] = s.mvc[j] / total;
}

// The surface's slope (rise per run) outward from a loop vertex, in the plane through it that
// holds the loop's direction there (`chord`, previous to next loop vertex) and the offset to
// its ring point: the part of the ring's rise that the loop's own slope along `chord` explains
// is taken off first, so a ring point that also lies along the loop does not read as steep.
// 0 (start flat) when the ring point is not outward of the loop, or when the slope is steeper
// than kMaxRingSlope (a crease, such as a ring point straight below on a cylinder's wall).
std::optional<double> outward_slope(const Vec3& chord, const Vec3& offset, const Vec3& n,
                                    const Vec3& out) {
  const Vec3 along = cross(n, out);  // in-plane unit vector along the loop
  const double chord_run = dot(chord, along);
  const double along_slope =
      std::abs(chord_run) > 1e-12 * norm(chord) ? dot(chord, n) / chord_run : 0.0;
  const double run = dot(offset, out);
  const double flat = std::hypot(run, dot(offset, along));
  if (!(run > 0.25 * flat) || !(flat > 1e-9 * norm(offset))) return std::nullopt;
  const double slope = (dot(offset, n) - along_slope * dot(offset, along)) / run;
  if (!(std::abs(slope) <= kMaxRingSlope)) return std::nullopt;
  return slope;
}

// Solves (A^T A) h = rhs for the heights. Conjugate gradients, preconditioned by
// (K D^-2 K)^-1: K is the uniform graph Laplacian of the interior (the positions stage's
// multifrontal Cholesky factorises it once), D its diagonal, and the normalised Laplacian rows
// of A are close to D^-1 K, so the preconditioned system is the identity up to the boundary
// rows and the weights; it converges in 6 (100 unknowns) to 15 (250,000) iterations to a
// relative residual of 1e-8, where a direct factorisation of the bi-Laplacian fills in badly
// (Eigen's sparse LDL^T took 37 s on 250,000 unknowns). `h` holds the start (the positions stage's
// heights) and the answer. False when the deadline passed.
bool solve_heights(const Eigen::SparseMatrix<double>& a, const Eigen::VectorXd& rhs,
                   const std::vector<std::vector<int>>& adj, const std::vector<int>& unknown,
                   const std::vector<int>& vertex_of, Eigen::VectorXd& h, int threads,
                   const Deadline& deadline) {
  const int m = static_cast<int>(h.size());
  detail::LaplacianGraph g;
  g.diagonal.assign(m, 0.0);
  g.start.assign(m + 1, 0);
  for (int u = 0; u < m; ++u) {
    const auto& nb = adj[vertex_of[u]];
    g.diagonal[u] = static_cast<double>(nb.size());
    for (int w : nb) g.start[u + 1] += unknown[w] >= 0;
  }
  for (int u = 0; u < m; ++u) g.start[u + 1] += g.start[u];
  g.adj.resize(g.start[m]);
  for (int u = 0, at = 0; u < m; ++u) {
    for (int w : adj[vertex_of[u]]) {
      if (unknown[w] >= 0) g.adj[at++] = unknown[w];
    }
  }
  detail::FrontalCholesky k;
  k.set_threads(threads);
  k.factorize(g);
  const Eigen::Map<const Eigen::VectorXd> diagonal(g.diagonal.data(), m);
  auto precondition = [&](const Eigen::VectorXd& r) {
    Eigen::VectorXd z = r;
    k.solve(z.data(), 1);
    z.array() *= diagonal.array().square();
    k.solve(z.data(), 1);
    return z;
  };
  const Eigen::SparseMatrix<double> at = a.transpose();
  auto apply = [&](const Eigen::VectorXd& x) -> Eigen::VectorXd { return at * (a * x); };
  Eigen::VectorXd r = rhs - apply(h);
  Eigen::VectorXd z = precondition(r);
  Eigen::VectorXd p = z;
  double rz = r.dot(z);
  const double stop = 1e-16 * std::max(rhs.squaredNorm(), 1e-300);
  for (int it = 0; it < 1000 && r.squaredNorm() > stop; ++it) {
    if (deadline.expired()) return false;
    const Eigen::VectorXd q = apply(p);
    const double alpha = rz / p.dot(q);
    h += alpha * p;
    r -= alpha * q;
    z = precondition(r);
    const double rz_next = r.dot(z);
    p = z + (rz_next / rz) * p;
    rz = rz_next;
  }
  return true;
}

}  // namespace

std::optional<Error> check_ring(const std::vector<Vec3>& ring, long long total) {
  if (static_cast<long long>(ring.size()) != total) {
    return make_error(ErrorCode::kInvalidField,
                      "boundary.ring needs exactly " + std::to_string(total) +
                          " points (one per boundary vertex, in order from corner 0), got " +
                          std::to_string(ring.size()),
                      "boundary.ring");
  }
  for (const auto& p : ring) {
    for (double c : p) {
      if (!std::isfinite(c))
        return make_error(ErrorCode::kInvalidField, "boundary.ring coordinates must be finite",
                          "boundary.ring");
    }
  }
  return std::nullopt;
}

Result<std::vector<Vec3>> continue_surface(const Topology& topology, std::vector<Vec3> positions,
                                           const std::vector<Vec3>& ring, int threads,
                                           const Deadline& deadline) {
  std::vector<int> loop;
  for (const auto& side : topology.sides) {
    for (size_t k = 0; k + 1 < side.size(); ++k) loop.push_back(side[k]);
  }
  if (auto err = check_ring(ring, static_cast<long long>(loop.size()))) return *err;
  const int nv = topology.num_vertices;
  const int nb = static_cast<int>(loop.size());
  if (nb < 3) return positions;

  // The plane: the loop's Newell normal, or the faces' when the loop encloses nothing.
  Vec3 n = newell([&](int i) -> const Vec3& { return positions[loop[i]]; }, nb);
  double loop_length = 0;
  for (int i = 0; i < nb; ++i)
    loop_length += norm(sub(positions[loop[(i + 1) % nb]], positions[loop[i]]));
  const double spacing = loop_length / nb;
  if (!(norm(n) > 1e-6 * loop_length * loop_length)) {
    n = {0, 0, 0};
    for (const auto& q : topology.faces) {
      const Vec3 f = newell([&](int i) -> const Vec3& { return positions[q[i]]; }, 4);
      for (int d = 0; d < 3; ++d) n[d] += f[d];
    }
  }
  if (!normalise(n) || !(spacing > 0)) return positions;
  Vec3 e1 = std::abs(n[0]) < 0.9 ? Vec3{1, 0, 0} : Vec3{0, 1, 0};
  e1 = cross(e1, n);
  normalise(e1);
  const Vec3 e2 = cross(n, e1);
  auto planar = [&](const Vec3& p) { return Planar{dot(p, e1), dot(p, e2)}; };

  // Unknowns: the interior vertices.
  std::vector<int> unknown(nv, 0), loop_index(nv, -1);
  for (int i = 0; i < nb; ++i) {
    unknown[loop[i]] = -1;
    loop_index[loop[i]] = i;
  }
  int m = 0;
  for (int v = 0; v < nv; ++v) {
    if (unknown[v] == 0) unknown[v] = m++;
  }
  if (m == 0) return positions;

  std::vector<std::vector<int>> adj(nv);
  auto link = [&](int a, int b) {
    if (std::find(adj[a].begin(), adj[a].end(), b) == adj[a].end()) adj[a].push_back(b);
  };
  for (const auto& q : topology.faces) {
    for (int k = 0; k < 4; ++k) {
      link(q[k], q[(k + 1) % 4]);
      link(q[(k + 1) % 4], q[k]);
    }
  }
  std::vector<double> height(nv);
  std::vector<Planar> flat(nv);
  for (int v = 0; v < nv; ++v) {
    height[v] = dot(positions[v], n);
    flat[v] = planar(positions[v]);
  }

  // One row per vertex whose Laplacian involves an unknown: sum_j w_j h_j - h_v.
  std::vector<Eigen::Triplet<double>> entries;
  std::vector<double> constant;
  std::vector<Stencil> nb_list;
  WeightScratch scratch;
  std::vector<double> w;
  int rows = 0;
  for (int v = 0; v < nv; ++v) {
    bool touches = unknown[v] >= 0;
    for (int u : adj[v]) touches = touches || unknown[u] >= 0;
    if (!touches) continue;
    nb_list.clear();
    for (int u : adj[v]) nb_list.push_back({flat[u], unknown[u], height[u]});
    const int i = loop_index[v];
    if (i >= 0) {
      // The ghost: the ring's outward slope at v, at the distance of v's interior neighbours.
      const Vec3& prev = positions[loop[(i + nb - 1) % nb]];
      const Vec3& next = positions[loop[(i + 1) % nb]];
      const Vec3 chord = sub(next, prev);
      Vec3 out = cross(chord, n);
      if (normalise(out)) {
        const auto slope = outward_slope(chord, sub(ring[i], positions[v]), n, out);
        double reach = 0;
        int inner = 0;
        for (int u : adj[v]) {
          if (unknown[u] < 0) continue;
          reach += std::hypot(flat[u].x - flat[v].x, flat[u].y - flat[v].y);
          ++inner;
        }
        reach = inner > 0 ? reach / inner : spacing;
        const Planar at{flat[v].x + reach * dot(out, e1), flat[v].y + reach * dot(out, e2)};
        nb_list.push_back({at, -1, height[v] + slope.value_or(0.0) * reach});
      }
    }
    weights(flat[v], nb_list, scratch, w);
    double c = unknown[v] >= 0 ? 0.0 : -height[v];
    if (unknown[v] >= 0) entries.emplace_back(rows, unknown[v], -1.0);
    for (size_t j = 0; j < nb_list.size(); ++j) {
      if (nb_list[j].unknown >= 0) {
        entries.emplace_back(rows, nb_list[j].unknown, w[j]);
      } else {
        c += w[j] * nb_list[j].height;
      }
    }
    constant.push_back(c);
    ++rows;
  }
  if (deadline.expired()) return deadline_error("the surface continuation");

  Eigen::SparseMatrix<double> a(rows, m);
  a.setFromTriplets(entries.begin(), entries.end());
  const Eigen::Map<const Eigen::VectorXd> cv(constant.data(), rows);
  const Eigen::VectorXd rhs = -(a.transpose() * cv);
  std::vector<int> vertex_of(m);
  for (int v = 0; v < nv; ++v) {
    if (unknown[v] >= 0) vertex_of[unknown[v]] = v;
  }
  Eigen::VectorXd h(m);
  for (int u = 0; u < m; ++u) h[u] = height[vertex_of[u]];
  if (!solve_heights(a, rhs, adj, unknown, vertex_of, h, threads, deadline) || deadline.expired())
    return deadline_error("the surface continuation");
  for (int v = 0; v < nv; ++v) {
    const int u = unknown[v];
    if (u < 0 || !std::isfinite(h[u])) continue;
    const double lift = h[u] - height[v];
    for (int d = 0; d < 3; ++d) positions[v][d] += lift * n[d];
  }
  return positions;
}

}  // namespace qp
