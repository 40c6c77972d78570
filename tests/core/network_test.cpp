// The network stage: the counts program against independent exact optima (exhaustive search on
// small programs, the classic T-join reduction on larger ones), previous counts with a fix,
// and the welded mesh of whole networks checked from its faces alone.
#include "qp/core/network/network.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <queue>
#include <set>

#include "classic_matching.h"
#include "network_cages.h"
#include "qp/core/network/counts.h"
#include "qp/core/select/select_pattern.h"
#include "qp/core/solve.h"

namespace qp {
namespace {

using testing::cube_network;
using testing::grid_network;
using testing::random_counts;

// Exhaustive optimum by depth-first search over every count within `window` of the rounded
// target (fixed curves at their count), pruned by the best total so far: (distance to previous,
// deviation), compared lexicographically. Independent of the core's reduction.
struct Exhaustive {
  const CountProblem& pb;
  int window;
  std::vector<int> x, best;
  std::pair<long long, double> best_cost{std::numeric_limits<long long>::max(), 0};
  std::vector<int> last_curve;  // per patch: its largest curve index (checked once assigned)
  std::vector<std::vector<int>> closing;  // per curve: the patches complete at it

  explicit Exhaustive(const CountProblem& p, int w) : pb(p), window(w) {
    const int nc = static_cast<int>(pb.targets.size());
    x.assign(nc, 0);
    closing.resize(nc);
    for (std::size_t p = 0; p < pb.patch_curves.size(); ++p) {
      const int m = *std::max_element(pb.patch_curves[p].begin(), pb.patch_curves[p].end());
      closing[m].push_back(static_cast<int>(p));
    }
    search(0, 0, 0.0);
  }
  bool patch_ok(int p) const {
    long long total = 0;
    for (int c : pb.patch_curves[p]) total += x[c];
    return total % 2 == 0 && total >= 4;
  }
  void search(int c, long long dist, double dev) {
    if (dist > best_cost.first || (dist == best_cost.first && dev > best_cost.second + 1e-9))
      return;
    if (c == static_cast<int>(x.size())) {
      if (dist < best_cost.first || dev < best_cost.second - 1e-9) {
        best_cost = {dist, dev};
        best = x;
      }
      return;
    }
    const double t = pb.targets[c];
    const int r = std::max(1, static_cast<int>(std::lround(t)));
    int lo = std::max(1, r - window), hi = r + window;
    if (pb.fixed[c]) lo = hi = pb.fixed[c];
    for (int v = lo; v <= hi; ++v) {
      x[c] = v;
      bool ok = true;
      for (int p : closing[c]) ok = ok && patch_ok(p);
      if (!ok) continue;
      const long long d = pb.previous[c] ? std::abs(v - pb.previous[c]) : 0;
      search(c + 1, dist + d, dev + std::abs(v - t));
    }
  }
};

void expect_valid(const CountProblem& pb, const std::vector<int>& counts) {
  for (std::size_t c = 0; c < counts.size(); ++c) {
    EXPECT_GE(counts[c], 1);
    if (pb.fixed[c]) {
      EXPECT_EQ(counts[c], pb.fixed[c]) << "curve " << c;
    }
  }
  for (const auto& list : pb.patch_curves) {
    long long total = 0;
    for (int c : list) total += counts[c];
    EXPECT_EQ(total % 2, 0);
    EXPECT_GE(total, 4);
  }
}

TEST(NetworkCounts, equal_the_exhaustive_optimum_on_small_programs) {
  int compared = 0, infeasible = 0;
  for (unsigned seed = 0; seed < 300; ++seed) {
    const int patches = 1 + static_cast<int>(seed % 5);
    CountProblem pb = random_counts(patches, static_cast<int>(seed % 3), seed, 0.15);
    if (pb.targets.size() > 16) continue;
    Exhaustive ref(pb, 3);
    auto got = solve_counts(pb);
    if (ref.best.empty()) {
      // No valid counts within the window: the fixed counts rule every choice out.
      EXPECT_FALSE(got.ok()) << "seed " << seed;
      if (!got.ok()) {
        EXPECT_EQ(got.error().code, ErrorCode::kCountsInfeasible);
        EXPECT_EQ(got.error().field.rfind("patches[", 0), 0u) << got.error().field;
      }
      ++infeasible;
      continue;
    }
    ASSERT_TRUE(got.ok()) << "seed " << seed << ": " << got.error().message;
    expect_valid(pb, got->counts);
    EXPECT_NEAR(got->deviation, ref.best_cost.second, 1e-5) << "seed " << seed;
    EXPECT_TRUE(got->optimal);
    ++compared;
  }
  EXPECT_GT(compared, 150);
  EXPECT_GT(infeasible, 0);
}

TEST(NetworkCounts, two_sided_patches_never_get_total_two) {
  // A chain of lenses whose curves all want one edge: each lens needs a curve of 2 or more
  // (or both at 3, ...), and the exhaustive search agrees on the cheapest way.
  for (int k = 1; k <= 5; ++k) {
    CountProblem pb;
    for (int c = 0; c <= k; ++c) pb.targets.push_back(1.0);
    pb.patch_curves.push_back({0, k, 100});  // a triangle closing the chain...
    pb.targets.push_back(1.0);               // ...with a third curve
    pb.patch_curves.back()[2] = k + 1;
    for (int i = 1; i <= k; ++i) pb.patch_curves.push_back({i - 1, i});
    pb.fixed.assign(pb.targets.size(), 0);
    pb.previous.assign(pb.targets.size(), 0);
    Exhaustive ref(pb, 3);
    auto got = solve_counts(pb);
    ASSERT_TRUE(got.ok()) << got.error().message;
    expect_valid(pb, got->counts);
    EXPECT_NEAR(got->deviation, ref.best_cost.second, 1e-9) << k;
  }
  // A ring of lenses (a sphere of lunes) and a lens fixed at (1, 1): the latter is refused.
  CountProblem ring;
  ring.targets = {1, 1, 1, 1};
  ring.patch_curves = {{0, 1}, {1, 2}, {2, 3}, {3, 0}};
  ring.fixed.assign(4, 0);
  ring.previous.assign(4, 0);
  auto got = solve_counts(ring);
  ASSERT_TRUE(got.ok());
  expect_valid(ring, got->counts);
  EXPECT_NEAR(got->deviation, Exhaustive(ring, 3).best_cost.second, 1e-9);
  ring.fixed = {1, 1, 0, 0};
  auto refused = solve_counts(ring);
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.error().code, ErrorCode::kCountsInfeasible);
  EXPECT_EQ(refused.error().field, "patches[0]");
}

TEST(NetworkCounts, previous_with_a_fix_moves_the_fewest_others) {
  int compared = 0;
  for (unsigned seed = 0; seed < 200; ++seed) {
    CountProblem pb =
        random_counts(1 + static_cast<int>(seed % 4), static_cast<int>(seed % 2), 1000 + seed, 0.0);
    if (pb.targets.size() > 14) continue;
    auto first = solve_counts(pb);
    ASSERT_TRUE(first.ok());
    // The answer becomes `previous`; one curve is fixed one or two edges away.
    pb.previous = first->counts;
    const std::size_t c = seed % pb.targets.size();
    pb.fixed[c] =
        std::max(1, first->counts[c] + (seed % 2 ? 1 : -1) * (1 + static_cast<int>(seed % 3 == 0)));
    Exhaustive ref(pb, 3);
    auto got = solve_counts(pb);
    if (ref.best.empty()) {
      EXPECT_FALSE(got.ok());
      continue;
    }
    ASSERT_TRUE(got.ok()) << got.error().message;
    expect_valid(pb, got->counts);
    EXPECT_EQ(got->distance, ref.best_cost.first) << "seed " << seed;
    EXPECT_NEAR(got->deviation, ref.best_cost.second, 1e-5) << "seed " << seed;
    ++compared;
  }
  EXPECT_GT(compared, 100);
}

// The classic reduction (Edmonds and Johnson): shortest paths between the odd patches, then
// a minimum-weight perfect matching on them, the border node free. For programs without
// two-sided patches; costs in doubles.
double classic_t_join(const CountProblem& pb) {
  const int np = static_cast<int>(pb.patch_curves.size());
  const int nc = static_cast<int>(pb.targets.size());
  const int border = np;
  std::vector<std::array<int, 2>> ends(nc, {-1, -1});
  for (int p = 0; p < np; ++p) {
    for (int c : pb.patch_curves[p]) (ends[c][0] < 0 ? ends[c][0] : ends[c][1]) = p;
  }
  std::vector<int> parity(np + 1, 0);
  std::vector<std::vector<std::pair<int, double>>> adj(np + 1);
  double base = 0;
  for (int c = 0; c < nc; ++c) {
    const double t = pb.targets[c];
    const int r = std::max(1, static_cast<int>(std::floor(t + 0.5)));
    base += std::abs(r - t);
    const int a = ends[c][0] < 0 ? border : ends[c][0], b = ends[c][1] < 0 ? border : ends[c][1];
    parity[a] ^= r % 2;
    parity[b] ^= r % 2;
    const double up = std::abs(r + 1 - t), down = r > 1 ? std::abs(r - 1 - t) : 1e18;
    const double w = std::min(up, down) - std::abs(r - t);
    adj[a].push_back({b, w});
    adj[b].push_back({a, w});
  }
  std::vector<int> odd;
  for (int p = 0; p < np; ++p) {
    if (parity[p]) odd.push_back(p);
  }
  if (odd.size() % 2) odd.push_back(border);
  const int m = static_cast<int>(odd.size());
  if (m == 0) return base;
  std::vector<std::vector<double>> dist(m);
  for (int i = 0; i < m; ++i) {
    std::vector<double> d(np + 1, 1e18);
    using Item = std::pair<double, int>;
    std::priority_queue<Item, std::vector<Item>, std::greater<Item>> q;
    d[odd[i]] = 0;
    q.push({0, odd[i]});
    while (!q.empty()) {
      auto [dv, v] = q.top();
      q.pop();
      if (dv > d[v]) continue;
      for (auto [w, cost] : adj[v]) {
        if (dv + cost < d[w]) {
          d[w] = dv + cost;
          q.push({d[w], w});
        }
      }
    }
    for (int j = 0; j < m; ++j) dist[i].push_back(d[odd[j]]);
  }
  return base + testing::min_perfect_matching_weight(dist);
}

TEST(NetworkCounts, equal_the_classic_reduction_on_networks_up_to_a_thousand_patches) {
  for (auto [nx, ny, seed] :
       std::vector<std::array<int, 3>>{{10, 10, 1}, {20, 25, 2}, {30, 33, 3}}) {
    NetworkRequest r = grid_network(nx, ny, 0.3, seed, 0.2, 0.1);
    r.edge_length = 0.37;
    r.regularity = 0;  // the L1 program alone
    auto g = build_network(r);
    ASSERT_TRUE(g.ok());
    auto got = solve_counts(g->problem);
    ASSERT_TRUE(got.ok());
    expect_valid(g->problem, got->counts);
    EXPECT_NEAR(got->deviation, classic_t_join(g->problem), 1e-4) << nx << "x" << ny;
    EXPECT_GE(g->problem.patch_curves.size(), static_cast<std::size_t>(nx * ny * 9 / 10));
  }
  // Closed: the cube's surface has no border node.
  NetworkRequest cube = cube_network(6);
  cube.edge_length = 0.4;
  cube.regularity = 0;
  auto g = build_network(cube);
  ASSERT_TRUE(g.ok());
  auto got = solve_counts(g->problem);
  ASSERT_TRUE(got.ok());
  EXPECT_NEAR(got->deviation, classic_t_join(g->problem), 1e-6);
}

// Builds edges and orientation from the welded mesh's faces alone.
struct MeshFacts {
  int vertices = 0, edges = 0, faces = 0, border_edges = 0, non_manifold_edges = 0,
      repeated_directed = 0, non_quads = 0;
  std::vector<int> valence;
};

MeshFacts facts_of(const QuadMesh& m) {
  MeshFacts f;
  f.vertices = static_cast<int>(m.vertices.size());
  f.faces = static_cast<int>(m.faces.size());
  std::map<std::pair<int, int>, int> directed, undirected;
  for (const Quad& q : m.faces) {
    if (face_size(q) != 4) ++f.non_quads;
    for (int k = 0; k < 4; ++k) {
      const int a = q[k], b = q[(k + 1) % 4];
      if (++directed[{a, b}] > 1) ++f.repeated_directed;
      ++undirected[{std::min(a, b), std::max(a, b)}];
    }
  }
  f.valence.assign(f.vertices, 0);
  for (auto [e, n] : undirected) {
    ++f.edges;
    if (n == 1) ++f.border_edges;
    if (n > 2) ++f.non_manifold_edges;
    ++f.valence[e.first];
    ++f.valence[e.second];
  }
  return f;
}

void expect_conforming(const NetworkRequest& r, const NetworkSolution& s) {
  const MeshFacts f = facts_of(s.mesh);
  EXPECT_EQ(f.non_quads, 0);
  EXPECT_EQ(f.non_manifold_edges, 0);
  EXPECT_EQ(f.repeated_directed, 0) << "one orientation";
  // Euler characteristic of the cage: its vertices, curves and patches.
  const int cage_chi = static_cast<int>(r.vertices.size()) - static_cast<int>(s.curves.size()) +
                       static_cast<int>(r.patches.size());
  EXPECT_EQ(f.vertices - f.edges + f.faces, cage_chi);
  int border = 0;
  for (const auto& c : s.curves) {
    if (c.patches[1] < 0) border += c.count;
  }
  EXPECT_EQ(f.border_edges, border);
  // Network vertices keep their place; every other vertex has valence 3..5 (on a border
  // curve one less edge).
  for (std::size_t v = 0; v < r.vertices.size(); ++v) {
    EXPECT_EQ(s.mesh.vertices[v], r.vertices[v]);
  }
  std::vector<char> on_border(f.vertices, 0);
  for (const auto& c : s.curves) {
    if (c.patches[1] >= 0) continue;
    for (int k = 0; k < c.count - 1; ++k) on_border[c.first_vertex + k] = 1;
  }
  for (int v = static_cast<int>(r.vertices.size()); v < f.vertices; ++v) {
    const int val = f.valence[v] + (on_border[v] ? 1 : 0);
    EXPECT_GE(val, 3) << "vertex " << v;
    EXPECT_LE(val, 5) << "vertex " << v;
  }
}

TEST(NetworkMesh, planar_grids_weld_into_one_conforming_mesh) {
  for (unsigned seed = 0; seed < 4; ++seed) {
    NetworkRequest r = grid_network(4 + seed, 3 + seed, 0.2, seed, 0.25, 0.15);
    r.edge_length = 0.21 + 0.05 * seed;
    auto s = solve_network(r);
    ASSERT_TRUE(s.ok()) << s.error().field << ": " << s.error().message;
    expect_conforming(r, *s);
    ASSERT_TRUE(s->quality.has_value());
    EXPECT_EQ(s->quality->inverted_quads, 0);
    EXPECT_LE(s->quality->max_valence, 5);
    for (std::size_t p = 0; p < r.patches.size(); ++p) {
      // Each patch's sides are its curves' counts, in its own order.
      const auto& fill = s->patches[p];
      ASSERT_EQ(fill.sides.size(), r.patches[p].size());
      EXPECT_GT(fill.face_count, 0);
    }
  }
}

// A cage as a planar decimation leaves it: 2 x 2 blocks of a jittered grid kept as quads (some
// split into triangles), merged into L-shaped octagons (non-convex, with two straight corners)
// plus a quad, or into whole octagons, all lifted onto a wavy height field (non-planar faces).
NetworkRequest decimated_like_cage(int blocks, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> coin(0, 1), jitter(-0.15, 0.15);
  NetworkRequest r;
  const int n = 2 * blocks;
  const auto id = [&](int i, int j) { return j * (n + 1) + i; };
  for (int j = 0; j <= n; ++j) {
    for (int i = 0; i <= n; ++i) {
      const bool border = i == 0 || j == 0 || i == n || j == n;
      const double x = i + (border ? 0 : jitter(rng)), y = j + (border ? 0 : jitter(rng));
      r.vertices.push_back({x, y, 0.35 * std::sin(1.1 * x) * std::cos(0.8 * y)});
    }
  }
  for (int bj = 0; bj < blocks; ++bj) {
    for (int bi = 0; bi < blocks; ++bi) {
      const int i = 2 * bi, j = 2 * bj;
      const double u = coin(rng);
      if (u < 0.3) {
        r.patches.push_back({id(i, j), id(i + 1, j), id(i + 2, j), id(i + 2, j + 1),
                             id(i + 1, j + 1), id(i + 1, j + 2), id(i, j + 2), id(i, j + 1)});
        r.patches.push_back(
            {id(i + 1, j + 1), id(i + 2, j + 1), id(i + 2, j + 2), id(i + 1, j + 2)});
      } else if (u < 0.45) {
        r.patches.push_back({id(i, j), id(i + 1, j), id(i + 2, j), id(i + 2, j + 1),
                             id(i + 2, j + 2), id(i + 1, j + 2), id(i, j + 2), id(i, j + 1)});
      } else {
        for (int dj = 0; dj < 2; ++dj) {
          for (int di = 0; di < 2; ++di) {
            const int a = id(i + di, j + dj), b = id(i + di + 1, j + dj),
                      c = id(i + di + 1, j + dj + 1), d = id(i + di, j + dj + 1);
            if (coin(rng) < 0.2) {
              r.patches.push_back({a, b, c});
              r.patches.push_back({a, c, d});
            } else {
              r.patches.push_back({a, b, c, d});
            }
          }
        }
      }
    }
  }
  return r;
}

// The welded valence of every vertex inside a curve is 3..5 (a border curve's counted one
// more, as a side), every vertex inside a patch has valence at most 5, no quad folds.
void expect_artist_valences(const NetworkRequest& r, const NetworkSolution& s,
                            const std::string& name) {
  const MeshFacts f = facts_of(s.mesh);
  std::vector<int> on_curve(f.vertices, 0);  // 1 between two patches, 2 on the border
  for (const auto& c : s.curves) {
    for (int k = 0; k < c.count - 1; ++k) on_curve[c.first_vertex + k] = c.patches[1] >= 0 ? 1 : 2;
  }
  int curve_bad = 0, inner_bad = 0;
  for (int v = static_cast<int>(r.vertices.size()); v < f.vertices; ++v) {
    const int val = f.valence[v] + (on_curve[v] == 2 ? 1 : 0);
    if (on_curve[v] != 0) {
      curve_bad += val < 3 || val > 5;
    } else {
      inner_bad += val > 5;
    }
  }
  EXPECT_EQ(curve_bad, 0) << name << ": curve vertices of valence 2 or above 5";
  EXPECT_EQ(inner_bad, 0) << name << ": patch-interior vertices above valence 5";
  ASSERT_TRUE(s.quality.has_value());
  EXPECT_EQ(s.quality->inverted_quads, 0) << name;
}

TEST(NetworkMesh, curves_keep_valences_three_to_five_on_tilings_spheres_and_decimated_cages) {
  // A tiling of about a thousand patches (quads, triangles, hexagons): rounding alone gives
  // patches whose layouts put a singularity or a straight corner on a shared curve at the
  // same vertex from both sides; the fill chooses their layouts together.
  NetworkRequest tiling = grid_network(32, 32, 0.25, 7, 0.15, 0.1);
  tiling.edge_length = 0.3;
  auto t = solve_network(tiling);
  ASSERT_TRUE(t.ok()) << t.error().message;
  expect_conforming(tiling, *t);
  expect_artist_valences(tiling, *t, "tiling");
  // A cube's quads pushed onto a sphere (non-planar quads on a closed surface).
  NetworkRequest sphere = cube_network(5);
  for (auto& v : sphere.vertices) {
    const double x = v[0] - 2.5, y = v[1] - 2.5, z = v[2] - 2.5;
    const double len = std::sqrt(x * x + y * y + z * z);
    v = {x / len, y / len, z / len};
  }
  sphere.edge_length = 0.11;
  auto s = solve_network(sphere);
  ASSERT_TRUE(s.ok()) << s.error().message;
  expect_artist_valences(sphere, *s, "sphere");
  for (unsigned seed = 0; seed < 3; ++seed) {
    NetworkRequest cage = decimated_like_cage(6, seed);
    cage.edge_length = 0.3 + 0.04 * seed;
    auto d = solve_network(cage);
    ASSERT_TRUE(d.ok()) << d.error().message;
    expect_conforming(cage, *d);
    expect_artist_valences(cage, *d, "decimated seed " + std::to_string(seed));
  }
}

TEST(NetworkMesh, a_closed_cube_surface_is_a_closed_mesh_of_genus_zero) {
  NetworkRequest r = cube_network(2);
  r.edge_length = 0.3;
  auto s = solve_network(r);
  ASSERT_TRUE(s.ok()) << s.error().message;
  expect_conforming(r, *s);
  const MeshFacts f = facts_of(s->mesh);
  EXPECT_EQ(f.border_edges, 0);
  EXPECT_EQ(f.vertices - f.edges + f.faces, 2);
}

TEST(NetworkMesh, curves_with_polylines_are_sampled_once_for_both_patches) {
  // Two quads sharing a bent curve: both use its points, so the weld is exact.
  NetworkRequest r;
  r.vertices = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {2, 1, 0}, {1, 1, 0}, {0, 1, 0}};
  r.patches = {{0, 1, 4, 5}, {1, 2, 3, 4}};
  r.curves = {{{1, 4}, {{1.2, 0.3, 0}, {1.2, 0.7, 0}}}};
  r.edge_length = 0.25;
  auto s = solve_network(r);
  ASSERT_TRUE(s.ok()) << s.error().message;
  expect_conforming(r, *s);
  const auto& bent = s->curves[0];
  EXPECT_EQ(bent.ends, (std::array<int, 2>{1, 4}));
  EXPECT_EQ(bent.count, static_cast<int>(std::lround(bent.length / 0.25)) + (0));
  // Interior points of the bent curve lie on its polyline (x = 1.2 between y 0.3 and 0.7).
  int on_bend = 0;
  for (int k = 0; k < bent.count - 1; ++k) {
    const Vec3& p = s->mesh.vertices[bent.first_vertex + k];
    if (std::abs(p[0] - 1.2) < 1e-12) ++on_bend;
  }
  EXPECT_GT(on_bend, 0);
}

TEST(NetworkMesh, fixed_counts_are_kept_and_odd_fixes_are_refused) {
  NetworkRequest r = grid_network(3, 3, 0.0, 7);
  r.edge_length = 0.25;
  r.fixed = {{{0, 1}, -1, 6}};
  auto s = solve_network(r);
  ASSERT_TRUE(s.ok()) << s.error().message;
  for (const auto& c : s->curves) {
    if (c.ends == std::array<int, 2>{0, 1}) {
      EXPECT_EQ(c.count, 6);
    }
  }
  expect_conforming(r, *s);
  // A single quad with three sides fixed odd-summing and the fourth fixed too: no valid total.
  NetworkRequest one;
  one.vertices = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  one.patches = {{0, 1, 2, 3}};
  one.edge_length = 0.5;
  one.fixed = {{{0, 1}, -1, 2}, {{1, 2}, -1, 2}, {{2, 3}, -1, 2}, {{3, 0}, -1, 3}};
  auto refused = solve_network(one);
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.error().code, ErrorCode::kCountsInfeasible);
  EXPECT_EQ(refused.error().field, "patches[0]");
}

TEST(NetworkErrors, bad_networks_name_the_patch_or_curve) {
  const auto error_of = [](NetworkRequest r) {
    if (r.edge_length == 0) r.edge_length = 0.5;
    auto s = solve_network(r);
    EXPECT_FALSE(s.ok());
    return s.ok() ? Error{ErrorCode::kInternal, "", ""} : s.error();
  };
  NetworkRequest base;
  base.vertices = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {2, 0, 0}};
  NetworkRequest r = base;
  EXPECT_EQ(error_of(r).field, "patches");  // none
  r.patches = {{0, 1, 2, 7}};
  EXPECT_EQ(error_of(r).field, "patches[0][3]");
  r.patches = {{0, 1, 2, 1}};
  EXPECT_EQ(error_of(r).field, "patches[0]");
  r.patches = {std::vector<int>(17, 0)};
  EXPECT_EQ(error_of(r).code, ErrorCode::kUnsupportedSides);
  r.patches = {{0, 1, 2}, {0, 1, 3}};  // both walk 0 -> 1
  EXPECT_EQ(error_of(r).field, "patches[1]");
  r.patches = {{0, 1, 2}, {1, 0, 3}, {0, 1, 4}};  // a third patch on 0-1
  auto third = error_of(r);
  EXPECT_EQ(third.field, "patches[2]");
  EXPECT_NE(third.message.find("third"), std::string::npos);
  r = base;
  r.vertices[3] = r.vertices[0];
  r.patches = {{0, 1, 2, 3}};
  EXPECT_EQ(error_of(r).field, "patches[0]");  // the curve 3-0 has zero length
  r = base;
  r.vertices[2][1] = std::nan("");
  r.patches = {{0, 1, 2, 3}};
  EXPECT_EQ(error_of(r).field, "vertices[2]");
  r = base;
  r.patches = {{0, 1, 2, 3}};
  r.fixed = {{{0, 2}, -1, 3}};
  EXPECT_EQ(error_of(r).field, "fixed[0]");
  r.fixed.clear();
  r.limits.max_patches = 0;
  EXPECT_EQ(error_of(r).code, ErrorCode::kTooLarge);
  r.limits = {};
  r.edge_length = 1e-4;  // 10,000 edges a side
  EXPECT_EQ(error_of(r).code, ErrorCode::kTooLarge);
}

TEST(NetworkFeasibility, every_even_total_of_at_least_four_is_fillable_for_two_to_sixteen_sides) {
  // What the counts program assumes: beyond parity, only a two-sided total of 2 is refused.
  for (int n = 2; n <= 6; ++n) {
    std::vector<int> sides(n, 1);
    // Every side vector with sides 1..4.
    for (;;) {
      int total = 0;
      for (int s : sides) total += s;
      if (total % 2 == 0 && total >= 4) {
        PatchRequest pr;
        pr.sides = sides;
        pr.positions = false;
        auto s = solve(pr);
        EXPECT_TRUE(s.ok()) << n << " sides";
      }
      int k = 0;
      while (k < n && ++sides[k] > 4) sides[k++] = 1;
      if (k == n) break;
    }
  }
  std::mt19937 rng(5);
  for (int n = 7; n <= 16; ++n) {
    for (int trial = 0; trial < 3; ++trial) {
      std::vector<int> sides(n);
      int total = 0;
      for (int& s : sides) total += (s = 1 + static_cast<int>(rng() % 3));
      if (total % 2) ++sides[0];
      PatchRequest pr;
      pr.sides = sides;
      pr.positions = false;
      EXPECT_TRUE(solve(pr).ok()) << n << " sides";
    }
  }
  PatchRequest two;
  two.sides = {1, 1};
  EXPECT_FALSE(solve(two).ok());
}

}  // namespace
}  // namespace qp
