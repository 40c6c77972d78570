// Positions. The paper's geometry: the uniform Laplacian and the regular N-gon, bit for bit;
// the two solver backends agree on real patch meshes. The default geometry: a boundary
// with equal edges where the counts allow, and fold-free positions on non-convex and 3D
// boundaries (the notched examples, hand-made ones, random simple polygons, lifted ones),
// deterministic for any thread count, stopped by a deadline.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <numbers>
#include <random>
#include <set>

#include "boundary_shapes.h"
#include "geometry/laplacian_solver.h"
#include "qp/core/catalogue/catalogue.h"
#include "qp/core/decompose/decompose.h"
#include "qp/core/fill/fill_patch.h"
#include "qp/core/quality/quality.h"
#include "qp/core/select/select_pattern.h"
#include "qp/core/topology/build_topology.h"
#include "solve_patch.h"

namespace {

using qp::Geometry;
using qp::testing::Shape;

qp::Result<qp::Quadrangulation> fill(const Shape& s, Geometry g) {
  qp::PatchRequest opts;
  opts.context.geometry = g;
  opts.context.boundary = s.boundary;
  return qp::testing::solve_patch(s.sides, opts);
}

qp::Result<qp::Quadrangulation> fill(const std::vector<int>& sides, Geometry g) {
  return fill(Shape{"", sides, {}}, g);
}

// FNV-1a over the bytes of every coordinate.
unsigned long long fingerprint(const std::vector<qp::Vec3>& v) {
  unsigned long long h = 1469598103934665603ull;
  for (const auto& p : v) {
    for (double c : p) {
      unsigned char b[8];
      std::memcpy(b, &c, 8);
      for (unsigned char x : b) {
        h ^= x;
        h *= 1099511628211ull;
      }
    }
  }
  return h;
}

double worst_laplacian_residual(const qp::QuadMesh& m) {
  const int nv = static_cast<int>(m.vertices.size());
  std::vector<std::set<int>> nbr(nv);
  for (const auto& q : m.faces) {
    for (int k = 0; k < 4; ++k) {
      nbr[q[k]].insert(q[(k + 1) % 4]);
      nbr[q[(k + 1) % 4]].insert(q[k]);
    }
  }
  std::vector<char> boundary(nv, 0);
  for (const auto& s : m.sides) {
    for (int v : s) boundary[v] = 1;
  }
  double worst = 0;
  for (int v = 0; v < nv; ++v) {
    if (boundary[v]) continue;
    for (int d = 0; d < 3; ++d) {
      double avg = 0;
      for (int w : nbr[v]) avg += m.vertices[w][d];
      avg /= static_cast<double>(nbr[v].size());
      worst = std::max(worst, std::abs(avg - m.vertices[v][d]));
    }
  }
  return worst;
}

std::vector<qp::Vec3> boundary_loop(const qp::QuadMesh& m) {
  std::vector<qp::Vec3> out;
  for (const auto& s : m.sides) {
    for (size_t k = 0; k + 1 < s.size(); ++k) out.push_back(m.vertices[s[k]]);
  }
  return out;
}

// Above six sides the first decomposition of the chain search alone
// (DecomposeOptions::chain_search_only), so that the fingerprints below test the positions and
// not the layout the ranking picks.
qp::Decomposition chain_decomposition(const std::vector<int>& sides) {
  qp::DecomposeOptions o;
  o.chain_search_only = true;
  return qp::decomposition_candidates(sides, o).front();
}

qp::Topology topology_of(const std::vector<int>& sides) {
  if (sides.size() > 6) return chain_decomposition(sides).topology;
  auto c = qp::select_default(sides);
  return qp::build_topology(*qp::find_pattern(static_cast<int>(sides.size()), c->id), c->variables,
                            c->permutation);
}

// ---- the paper's geometry -----------------------------------------------------------------

TEST(LaplacianGeometry, is_the_paper_bit_for_bit) {
  // Fingerprints of the paper's positions (uniform Laplacian on the regular N-gon) on this
  // platform (x86-64, SSE2; another compiler's floating-point contraction may differ). They pin
  // the solver's rounding too: the small systems come from the envelope factorisation, the
  // 6-sided patch of sides 44 to 117 from the multifrontal one.
  struct Case {
    std::vector<int> sides;
    std::vector<qp::Vec3> corners;
    unsigned long long fnv;
  };
  const std::vector<Case> cases = {
      {{8, 6, 4, 10}, {}, 0x8da2542cad1465d6ull},
      {{1, 10, 3}, {}, 0x28a82d5c8eb7d72cull},
      {{3, 3, 3, 1, 10}, {}, 0xd3037939a7c759adull},
      {{2, 4, 10, 2, 4}, {}, 0x51e12d1a92e1958cull},
      {{20, 1, 1}, {}, 0xd6fb7405f8c7df95ull},
      {{9, 3}, {}, 0x9914ecd431a1873aull},
      {{68, 44, 83, 68, 112, 117}, {}, 0x97789dd39f6a475cull},
      {{5, 4, 3, 6, 2, 7, 1, 8, 4, 2}, {}, 0x3dc4eaa1a6ad3bedull},
      {{3, 5, 2, 4, 6, 1, 3}, {}, 0x9c3bd5dec3c2459full},
      {{4, 4, 4, 4, 4},
       {{0, 0, 0}, {2, 0, 0}, {2, 2, 0}, {1, 0.6, 0}, {0, 2, 0}},
       0x6e74f146d6fa9ad7ull},
      {{8, 6, 4, 10}, {{0, 0, 1}, {2, 0, 1}, {2, 2, 3}, {0, 2, 3}}, 0xdfd252fa0edc3e11ull},
  };
  for (const auto& c : cases) {
    Shape s{"", c.sides, {}};
    if (!c.corners.empty()) {
      s.boundary.kind = qp::BoundarySpec::Kind::kCorners;
      s.boundary.points = c.corners;
    }
    qp::PatchRequest opts;
    opts.context.geometry = Geometry::kLaplacian;
    opts.context.boundary = s.boundary;
    auto q = c.sides.size() > 6
                 ? qp::fill_patch(c.sides, chain_decomposition(c.sides), {.context = opts.context})
                 : qp::testing::solve_patch(c.sides, opts);
    ASSERT_TRUE(q.ok());
    EXPECT_EQ(fingerprint(q->mesh.vertices), c.fnv) << ::testing::PrintToString(c.sides);
    // The same through the positions stage's own entry points.
    const qp::Topology t = topology_of(c.sides);
    auto b = qp::boundary_positions(c.sides, s.boundary);
    ASSERT_TRUE(b.ok());
    EXPECT_EQ(fingerprint(qp::place_vertices(t, *b)), c.fnv);
    EXPECT_EQ(fingerprint(qp::place_vertices(t, *b, 2)), c.fnv);
  }
}

TEST(LaplacianGeometry, interior_vertices_are_the_average_of_their_neighbours) {
  for (const std::vector<int>& sides : std::vector<std::vector<int>>{{8, 6, 4, 10},
                                                                     {4, 6, 8, 2, 6},
                                                                     {3, 5, 7, 9, 4, 2},
                                                                     {60, 40, 80, 20},
                                                                     {100, 100, 100, 100},
                                                                     {68, 44, 83, 68, 112, 117},
                                                                     {11, 5, 8},
                                                                     {9, 3}}) {
    auto q = fill(sides, Geometry::kLaplacian);
    ASSERT_TRUE(q.ok());
    EXPECT_LT(worst_laplacian_residual(q->mesh), 1e-9) << ::testing::PrintToString(sides);
  }
}

TEST(LaplacianGeometry, boundary_points_are_kept_and_zero_coordinates_stay_zero) {
  Shape s{"", {8, 6, 4, 10}, {}};
  s.boundary.kind = qp::BoundarySpec::Kind::kCorners;
  s.boundary.points = {{0, 0, 1}, {2, 0, 1}, {2, 2, 3}, {0, 2, 3}};
  auto q = fill(s, Geometry::kLaplacian);
  ASSERT_TRUE(q.ok());
  const auto& m = q->mesh;
  EXPECT_EQ(m.vertices[m.corners[2]], (qp::Vec3{2, 2, 3}));
  EXPECT_LT(worst_laplacian_residual(m), 1e-9);
  bool z_varies = false;
  for (const auto& v : m.vertices) z_varies = z_varies || (v[2] > 1.0 + 1e-9 && v[2] < 3.0 - 1e-9);
  EXPECT_TRUE(z_varies);  // the third coordinate is solved when the boundary uses it
  auto flat = fill(s.sides, Geometry::kLaplacian);
  for (const auto& v : flat->mesh.vertices) EXPECT_EQ(v[2], 0.0);
}

// ---- solver seam ------------------------------------------------------------------------------

TEST(SolverSeam, frontal_and_eigen_backends_agree_on_catalogue_meshes) {
  std::vector<std::vector<int>> inputs;
  // Every catalogue pattern at a few side lists where it is the default, decompositions, large.
  std::set<std::string> seen;
  std::mt19937 rng(14);
  for (int n = 2; n <= 6; ++n) {
    for (int tries = 0; tries < 400; ++tries) {
      auto l = qp::testing::random_counts(rng, n, 10);
      auto c = qp::select_default(l);
      if (!c.ok()) continue;
      const std::string key = qp::find_pattern(n, c->id)->key();
      if (seen.insert(key).second) inputs.push_back(l);
    }
  }
  EXPECT_GE(seen.size(), 15u);
  for (const std::vector<int>& l : std::vector<std::vector<int>>{{3, 5, 2, 4, 6, 1, 3},
                                                                 {2, 2, 2, 2, 2, 2, 2, 2},
                                                                 {5, 4, 3, 6, 2, 7, 1, 8, 4, 2},
                                                                 {60, 40, 80, 20},
                                                                 {100, 100, 100, 100}})
    inputs.push_back(l);
  for (const auto& l : inputs) {
    const qp::Topology t = topology_of(l);
    auto b = qp::boundary_positions(l, {});
    const auto frontal =
        qp::detail::laplacian_positions(t, *b, 1, qp::detail::SolverBackend::kFrontal);
    const auto eigen =
        qp::detail::laplacian_positions(t, *b, 1, qp::detail::SolverBackend::kEigenSimplicial);
    ASSERT_EQ(frontal.size(), eigen.size());
    double worst = 0;
    for (size_t v = 0; v < frontal.size(); ++v) {
      for (int d = 0; d < 3; ++d) worst = std::max(worst, std::abs(frontal[v][d] - eigen[v][d]));
    }
    EXPECT_LT(worst, 1e-11) << ::testing::PrintToString(l);  // positions are O(1)
  }
}

TEST(SolverSeam, weighted_graphs_solve_alike_in_both_backends) {
  // A 30 x 30 grid with diagonals (the coupling pattern of the optimiser's Newton systems),
  // random off-diagonal weights of both signs, diagonally dominant.
  const int side = 30, n = side * side;
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> w(-1.0, 1.0);
  std::vector<std::vector<std::pair<int, double>>> rows(n);
  for (int r = 0; r < side; ++r) {
    for (int c = 0; c < side; ++c) {
      const int u = r * side + c;
      for (auto [dr, dc] : {std::pair{0, 1}, {1, 0}, {1, 1}, {1, -1}}) {
        const int rr = r + dr, cc = c + dc;
        if (rr >= side || cc < 0 || cc >= side) continue;
        const double x = w(rng);
        rows[u].push_back({rr * side + cc, x});
        rows[rr * side + cc].push_back({u, x});
      }
    }
  }
  qp::detail::LaplacianGraph g;
  g.start.push_back(0);
  for (int u = 0; u < n; ++u) {
    double sum = 1.0;
    for (auto [v, x] : rows[u]) {
      g.adj.push_back(v);
      g.weight.push_back(x);
      sum += std::abs(x);
    }
    g.diagonal.push_back(sum);
    g.start.push_back(static_cast<int>(g.adj.size()));
  }
  std::vector<double> b(2 * n);
  for (double& x : b) x = w(rng);
  std::vector<double> xf = b, xe = b;
  qp::detail::make_laplacian_solver(qp::detail::SolverBackend::kFrontal)
      ->factorize_and_solve(g, xf.data(), 2);
  qp::detail::make_laplacian_solver(qp::detail::SolverBackend::kEigenSimplicial)
      ->factorize_and_solve(g, xe.data(), 2);
  double worst = 0, residual = 0;
  for (int k = 0; k < 2; ++k) {
    for (int u = 0; u < n; ++u) {
      worst = std::max(worst, std::abs(xf[k * n + u] - xe[k * n + u]));
      double ax = g.diagonal[u] * xf[k * n + u];
      for (int t = g.start[u]; t < g.start[u + 1]; ++t) ax += g.weight[t] * xf[k * n + g.adj[t]];
      residual = std::max(residual, std::abs(ax - b[k * n + u]));
    }
  }
  EXPECT_LT(worst, 1e-12);
  EXPECT_LT(residual, 1e-12);
}

// ---- default boundary -------------------------------------------------------------------------

TEST(DefaultBoundary, has_equal_edges_on_the_cyclic_polygon_when_it_exists) {
  for (const std::vector<int>& sides : std::vector<std::vector<int>>{{8, 6, 4, 10},
                                                                     {3, 4, 5},
                                                                     {7, 4, 4},
                                                                     {6, 6, 6, 6, 6, 6},
                                                                     {2, 4, 10, 2, 4},
                                                                     {5, 3, 6, 4, 2, 7, 1}}) {
    auto b = qp::boundary_positions(sides, {}, Geometry::kSmooth);
    ASSERT_TRUE(b.ok());
    const auto& p = *b;
    const size_t nb = p.size();
    const double first = std::hypot(p[1][0] - p[0][0], p[1][1] - p[0][1]);
    for (size_t i = 0; i < nb; ++i) {
      const auto& a = p[i];
      const auto& c = p[(i + 1) % nb];
      EXPECT_NEAR(std::hypot(c[0] - a[0], c[1] - a[1]), first, 1e-12 * first)
          << ::testing::PrintToString(sides) << " edge " << i;
      EXPECT_EQ(a[2], 0.0);
    }
    // Corners on the unit circle, side 0 horizontal at the bottom, counter-clockwise.
    int at = 0;
    double area = 0;
    for (size_t i = 0; i < nb; ++i)
      area += p[i][0] * p[(i + 1) % nb][1] - p[(i + 1) % nb][0] * p[i][1];
    EXPECT_GT(area, 0);
    for (int l : sides) {
      EXPECT_NEAR(std::hypot(p[at][0], p[at][1]), 1.0, 1e-12);
      at += l;
    }
    EXPECT_NEAR(p[0][1], p[sides[0]][1], 1e-12);
    EXPECT_LT(p[0][0], p[sides[0]][0]);
  }
  // (7, 4, 4): the centre lies outside (the 7-side subtends more than pi); still equal edges,
  // checked above; and the triangle is obtuse.
  auto b = qp::boundary_positions({7, 4, 4}, {}, Geometry::kSmooth);
  EXPECT_GT((*b)[7][1], 0.0);  // the apex is above side 0
}

TEST(DefaultBoundary, is_the_regular_polygon_otherwise_and_in_the_paper_geometry) {
  auto regular_corner0 = [](int n) {
    const double theta = -std::numbers::pi / 2 - std::numbers::pi / n;
    return qp::Vec3{std::cos(theta), std::sin(theta), 0.0};
  };
  // No cyclic polygon (the largest count not below the others' sum), or one with a corner
  // sharper than about 17 degrees (12, 1, 12).
  for (const std::vector<int>& sides :
       std::vector<std::vector<int>>{{1, 10, 3}, {3, 3, 3, 1, 10}, {20, 1, 1}, {12, 1, 12}}) {
    auto b = qp::boundary_positions(sides, {}, Geometry::kSmooth);
    auto paper = qp::boundary_positions(sides, {}, Geometry::kLaplacian);
    ASSERT_TRUE(b.ok());
    EXPECT_EQ(*b, *paper) << ::testing::PrintToString(sides);
    EXPECT_EQ((*b)[0], regular_corner0(static_cast<int>(sides.size())));
  }
  // The paper's geometry keeps the regular polygon where the default would not.
  auto paper = qp::boundary_positions({8, 6, 4, 10}, {}, Geometry::kLaplacian);
  EXPECT_EQ((*paper)[0], regular_corner0(4));
  EXPECT_EQ((*paper)[8],
            (qp::Vec3{std::cos(-std::numbers::pi / 4), std::sin(-std::numbers::pi / 4), 0}));
  // Two sides: the lens in both.
  EXPECT_EQ(*qp::boundary_positions({9, 3}, {}, Geometry::kSmooth),
            *qp::boundary_positions({9, 3}, {}, Geometry::kLaplacian));
  // The default geometry is the default everywhere, decompositions included.
  auto d = qp::testing::solve_patch({5, 3, 6, 4, 2, 7, 1});
  ASSERT_TRUE(d.ok());
  EXPECT_EQ(boundary_loop(d->mesh),
            *qp::boundary_positions({5, 3, 6, 4, 2, 7, 1}, {}, Geometry::kSmooth));
}

// ---- fold-free ---------------------------------------------------------------------------------

struct Tally {
  int shapes = 0, impossible = 0, smooth_free_poor = 0, laplacian_free_poor = 0,
      laplacian_inverted = 0;
};

// Fills `s` both ways; the default must have no fold unless no positions can avoid one (a chord
// of the topology leaves the polygon, or the folds are quads fixed by the boundary:
// boundary_shapes.h).
void expect_fold_free(const Shape& s, Tally& t) {
  auto smooth = fill(s, Geometry::kSmooth);
  auto paper = fill(s, Geometry::kLaplacian);
  ASSERT_TRUE(smooth.ok()) << s.name;
  ASSERT_TRUE(paper.ok()) << s.name;
  ++t.shapes;
  const auto& r = *smooth->quality;
  const qp::Topology topo{static_cast<int>(smooth->mesh.vertices.size()),
                          smooth->mesh.faces,
                          smooth->mesh.corners,
                          smooth->mesh.sides,
                          {}};
  if (qp::testing::no_fold_free_fill(topo, boundary_loop(smooth->mesh), r)) {
    ++t.impossible;
    return;
  }
  EXPECT_EQ(r.inverted_quads, 0) << s.name << " " << ::testing::PrintToString(s.sides);
  // The boundary stays exactly where it was put.
  EXPECT_EQ(boundary_loop(smooth->mesh), boundary_loop(paper->mesh)) << s.name;
  t.smooth_free_poor += r.free_poor_quads;
  t.laplacian_free_poor += paper->quality->free_poor_quads;
  t.laplacian_inverted += paper->quality->inverted_quads;
}

TEST(SmoothPositions, notched_shapes_are_fold_free_where_the_topology_admits_it) {
  const auto shapes = qp::testing::notched_shapes();
  for (int i = 0; i < 2; ++i) {  // arrow, thin star
    auto q = fill(shapes[i], Geometry::kSmooth);
    ASSERT_TRUE(q.ok());
    EXPECT_EQ(q->quality->inverted_quads, 0) << shapes[i].name;
    EXPECT_GT(fill(shapes[i], Geometry::kLaplacian)->quality->inverted_quads, 0);
  }
  // The C: some of its candidate decompositions join two boundary vertices across the notch,
  // so no positions can be fold-free with those topologies; another candidate admits it, the
  // default positions find a fold-free fill there, and the ranking's answer is fold-free on
  // this boundary (the paper's positions of the same layout fold).
  const Shape& c = shapes[2];
  auto b = qp::boundary_positions(c.sides, c.boundary, Geometry::kSmooth);
  qp::DecomposeOptions by_valences;  // no positions measured: the valence ranking alone
  by_valences.context.boundary = c.boundary;
  by_valences.measured = 0;
  auto ranked = qp::ranked_decompositions(c.sides, by_valences);
  ASSERT_TRUE(ranked.ok());
  bool some_cross = false;
  for (const auto& r : *ranked) {
    some_cross = some_cross || qp::testing::chord_leaves_polygon(r.decomposition.topology, *b);
  }
  EXPECT_TRUE(some_cross);
  auto q = fill(c, Geometry::kSmooth);
  ASSERT_TRUE(q.ok());
  EXPECT_EQ(q->quality->inverted_quads, 0);
  EXPECT_GT(q->quality->max_valence, 0);
  bool some_fold_free = false;
  for (const auto& d : qp::decomposition_candidates(c.sides)) {
    if (qp::testing::chord_leaves_polygon(d.topology, *b)) continue;
    auto pos = qp::place_vertices(d.topology, *b, qp::PositionOptions{});
    ASSERT_TRUE(pos.ok());
    const qp::QuadMesh m{*pos, d.topology.faces, d.topology.corners, d.topology.sides};
    some_fold_free = some_fold_free || qp::measure_quality(m).inverted_quads == 0;
  }
  EXPECT_TRUE(some_fold_free);
}

TEST(SmoothPositions, hand_made_non_convex_shapes_are_fold_free) {
  Tally t;
  for (const auto& s : qp::testing::more_nonconvex_shapes()) expect_fold_free(s, t);
  // None impossible: the comb's best-ranked decomposition has a chord across a tooth, and the
  // ranking then puts first the next one whose positions do not fold.
  EXPECT_EQ(t.impossible, 0);
  EXPECT_GT(t.laplacian_inverted, 0);
}

// Random simple polygons: star-shaped and random-walk ones, N = 3..6 with counts 1..12, and
// random walks with N = 7..10 (decompositions), in 2D and lifted to 3D by a random rotation and
// a bump. The default positions have no fold on any whose topology admits it and fewer poor
// quads than the Laplacian.
TEST(SmoothPositions, random_simple_polygons_are_fold_free_in_2d_and_3d) {
  std::mt19937 rng(2011);
  const std::vector<Shape> shapes = qp::testing::random_simple_shapes(rng, 100, 100, 25);
  Tally flat, lifted;
  for (const auto& s : shapes) {
    expect_fold_free(s, flat);
    expect_fold_free(qp::testing::lifted(s, rng, 0.25), lifted);
  }
  std::cout << "2D: " << flat.shapes << " shapes, " << flat.impossible
            << " with no fold-free fill; free poor quads " << flat.smooth_free_poor
            << " (Laplacian " << flat.laplacian_free_poor << ", inverted "
            << flat.laplacian_inverted << ")\n3D: " << lifted.shapes << " shapes, "
            << lifted.impossible << " with no fold-free fill; free poor quads "
            << lifted.smooth_free_poor << " (Laplacian " << lifted.laplacian_free_poor
            << ", inverted " << lifted.laplacian_inverted << ")\n";
  EXPECT_LT(flat.impossible, flat.shapes / 10);
  EXPECT_LT(flat.smooth_free_poor, flat.laplacian_free_poor);
  EXPECT_LT(lifted.smooth_free_poor, lifted.laplacian_free_poor);
}

TEST(SmoothPositions, saddles_and_loops_on_a_sphere_are_fold_free) {
  for (const std::vector<int>& sides : std::vector<std::vector<int>>{
           {4, 4, 4, 4}, {8, 6, 4, 10}, {2, 6, 2, 6}, {12, 12, 12, 12}, {3, 7, 5, 1}}) {
    auto q = fill(qp::testing::saddle(sides), Geometry::kSmooth);
    ASSERT_TRUE(q.ok());
    EXPECT_EQ(q->quality->inverted_quads, 0) << ::testing::PrintToString(sides);
  }
  for (const std::vector<int>& sides : std::vector<std::vector<int>>{{6, 6, 6, 6},
                                                                     {5, 3, 6, 4, 2},
                                                                     {4, 4, 4, 4, 4, 4},
                                                                     {10, 10, 10},
                                                                     {3, 5, 2, 4, 6, 2, 4}}) {
    auto q = fill(qp::testing::sphere_cap(sides), Geometry::kSmooth);
    ASSERT_TRUE(q.ok());
    EXPECT_EQ(q->quality->inverted_quads, 0) << ::testing::PrintToString(sides);
    // A loop on the sphere is not planar: the surface bulges, heights vary.
    double lo = 1e300, hi = -1e300;
    for (const auto& v : q->mesh.vertices) lo = std::min(lo, v[2]), hi = std::max(hi, v[2]);
    EXPECT_GT(hi - lo, 0.1);
  }
}

// A strip wrapped 300 degrees round a cylinder projects to no plane simply: the layout is a
// convex polygon by arc length, carried back by harmonic interpolation. Every quad then faces
// the same way round the cylinder (the patch's own normal cannot orient such a surface).
TEST(SmoothPositions, a_boundary_without_a_simple_projection_goes_round_the_cylinder) {
  const Shape s = qp::testing::wrapped_strip(20, 4);
  auto q = fill(s, Geometry::kSmooth);
  ASSERT_TRUE(q.ok());
  const auto& m = q->mesh;
  EXPECT_EQ(boundary_loop(m), s.boundary.points);
  int outward = 0, inward = 0;
  for (const auto& f : m.faces) {
    qp::Vec3 n{0, 0, 0}, c{0, 0, 0};
    for (int k = 0; k < 4; ++k) {
      const auto& a = m.vertices[f[k]];
      const auto& b = m.vertices[f[(k + 1) % 4]];
      n[0] += (a[1] - b[1]) * (a[2] + b[2]);
      n[1] += (a[2] - b[2]) * (a[0] + b[0]);
      n[2] += (a[0] - b[0]) * (a[1] + b[1]);
      for (int d = 0; d < 3; ++d) c[d] += 0.25 * a[d];
    }
    const double radial = n[0] * c[0] + n[1] * c[1];
    const double len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    if (radial > 0.2 * len * std::hypot(c[0], c[1])) ++outward;
    if (radial < -0.2 * len * std::hypot(c[0], c[1])) ++inward;
  }
  EXPECT_EQ(inward + outward, static_cast<int>(m.faces.size()));
  EXPECT_TRUE(inward == 0 || outward == 0);
}

TEST(SmoothPositions, the_sliver_examples_are_gone) {
  for (const std::vector<int>& sides :
       std::vector<std::vector<int>>{{1, 10, 3}, {3, 3, 3, 1, 10}, {2, 4, 10, 2, 4}, {20, 1, 1}}) {
    auto smooth = fill(sides, Geometry::kSmooth);
    auto paper = fill(sides, Geometry::kLaplacian);
    ASSERT_TRUE(smooth.ok());
    EXPECT_EQ(smooth->quality->free_poor_quads, 0) << ::testing::PrintToString(sides);
    EXPECT_GT(paper->quality->free_poor_quads, 0) << ::testing::PrintToString(sides);
    EXPECT_EQ(smooth->quality->inverted_quads, 0);
  }
}

TEST(SmoothPositions, are_deterministic_for_any_thread_count) {
  // Large patches (two-thread Laplacian from 2,048 interior vertices), one that the optimiser
  // works on, and non-convex ones.
  std::vector<Shape> shapes = qp::testing::notched_shapes();
  for (const std::vector<int>& l : std::vector<std::vector<int>>{
           {60, 40, 80, 20}, {120, 40, 41, 119}, {68, 44, 83, 68, 112, 117}, {1, 10, 3}})
    shapes.push_back(Shape{"", l, {}});
  for (const auto& s : shapes) {
    qp::PatchRequest one, two;
    one.context.boundary = two.context.boundary = s.boundary;
    one.context.threads = 1;
    two.context.threads = 2;
    auto a = qp::testing::solve_patch(s.sides, one);
    auto b = qp::testing::solve_patch(s.sides, two);
    auto c = qp::testing::solve_patch(s.sides, two);
    ASSERT_TRUE(a.ok() && b.ok() && c.ok());
    EXPECT_EQ(fingerprint(a->mesh.vertices), fingerprint(b->mesh.vertices)) << s.name;
    EXPECT_EQ(fingerprint(b->mesh.vertices), fingerprint(c->mesh.vertices)) << s.name;
  }
  // Telling the stage the default boundary is convex only skips a check.
  for (const std::vector<int>& l :
       std::vector<std::vector<int>>{{1, 10, 3}, {8, 6, 4, 10}, {9, 3}}) {
    const qp::Topology t = topology_of(l);
    auto b = qp::boundary_positions(l, {}, Geometry::kSmooth);
    qp::PositionOptions checked, told;
    told.convex_boundary = true;
    EXPECT_EQ(fingerprint(*qp::place_vertices(t, *b, checked)),
              fingerprint(*qp::place_vertices(t, *b, told)));
    EXPECT_EQ(fingerprint(*qp::place_vertices(t, *b, told)),
              fingerprint(fill(l, Geometry::kSmooth)->mesh.vertices));
  }
}

TEST(SmoothPositions, a_passed_deadline_stops_the_optimiser) {
  const qp::BoundarySpec arrow = qp::testing::notched_shapes()[0].boundary;  // needs untangling
  const std::vector<int> sides = {4, 4, 4, 4, 4};
  qp::PositionOptions late;
  late.context.deadline = qp::Deadline(qp::Deadline::Clock::now() - std::chrono::seconds(1));
  auto q = qp::place_vertices(topology_of(sides), *qp::boundary_positions(sides, arrow), late);
  ASSERT_FALSE(q.ok());
  EXPECT_EQ(q.error().code, qp::ErrorCode::kDeadlineExceeded);
  EXPECT_NE(q.error().message.find("positions"), std::string::npos);
  // The paper's geometry has no optimiser to stop; a patch that needs no work neither.
  late.context.geometry = Geometry::kLaplacian;
  EXPECT_TRUE(
      qp::place_vertices(topology_of(sides), *qp::boundary_positions(sides, arrow), late).ok());
  late.context.geometry = Geometry::kSmooth;
  const std::vector<int> square = {4, 4, 4, 4};
  EXPECT_TRUE(qp::place_vertices(topology_of(square),
                                 *qp::boundary_positions(square, {}, Geometry::kSmooth), late)
                  .ok());
}

TEST(SmoothPositions, keep_the_boundary_and_flat_or_constant_heights_exactly) {
  Shape s{"", {8, 6, 4, 10}, {}};
  s.boundary.kind = qp::BoundarySpec::Kind::kCorners;
  s.boundary.points = {{0, 0, 2.5}, {2, 0, 2.5}, {2, 2, 2.5}, {0, 2, 2.5}};
  auto q = fill(s, Geometry::kSmooth);
  ASSERT_TRUE(q.ok());
  for (const auto& v : q->mesh.vertices) EXPECT_EQ(v[2], 2.5);
  EXPECT_EQ(q->mesh.vertices[q->mesh.corners[2]], (qp::Vec3{2, 2, 2.5}));
  // Clockwise corners are laid out as given (the patch is filled from the other side).
  std::reverse(s.boundary.points.begin() + 1, s.boundary.points.end());
  auto cw = fill(s, Geometry::kSmooth);
  ASSERT_TRUE(cw.ok());
  EXPECT_EQ(cw->quality->inverted_quads, 0);
  for (const auto& v : cw->mesh.vertices) EXPECT_EQ(v[2], 2.5);
  auto flat = fill(s.sides, Geometry::kSmooth);
  for (const auto& v : flat->mesh.vertices) EXPECT_EQ(v[2], 0.0);
}

}  // namespace

namespace {

// The star-shaped polygons of the quality benchmark's non-convex set (same seed, drawn first).
std::vector<Shape> benchmark_stars() {
  std::mt19937 rng(1101);
  return qp::testing::random_simple_shapes(rng, 120, 0, 0);
}

TEST(SmoothPositions, a_paper_layout_that_folds_on_the_boundary_gives_way_to_a_fold_free_one) {
  int replaced = 0;
  for (const auto& s : benchmark_stars()) {
    auto smooth = fill(s, Geometry::kSmooth);
    ASSERT_TRUE(smooth.ok()) << s.name;
    // What the paper's selection gives, with the default positions on it.
    auto choice = qp::select_default(s.sides);
    ASSERT_TRUE(choice.ok());
    qp::PatchRequest opts;
    opts.context.boundary = s.boundary;
    auto paper_layout = qp::fill_patch(s.sides, *choice, {.context = opts.context});
    ASSERT_TRUE(paper_layout.ok());
    if (paper_layout->quality->inverted_quads == 0) {
      // No fold: the paper's layout is kept.
      EXPECT_EQ(smooth->mesh.faces, paper_layout->mesh.faces) << s.name;
      continue;
    }
    const qp::Topology topo{static_cast<int>(smooth->mesh.vertices.size()),
                            smooth->mesh.faces,
                            smooth->mesh.corners,
                            smooth->mesh.sides,
                            {}};
    if (smooth->quality->inverted_quads == 0) {
      ++replaced;
      EXPECT_NE(smooth->mesh.faces, paper_layout->mesh.faces) << s.name;
    } else {
      // Kept only when no layout the ranking offers could be filled without a fold.
      EXPECT_TRUE(
          qp::testing::no_fold_free_fill(topo, boundary_loop(smooth->mesh), *smooth->quality))
          << s.name;
    }
    // geometry laplacian is the paper's answer as it is: its layout, folds and all.
    auto paper = fill(s, Geometry::kLaplacian);
    ASSERT_TRUE(paper.ok());
    EXPECT_EQ(paper->mesh.faces, paper_layout->mesh.faces) << s.name;
  }
  EXPECT_GE(replaced, 3);  // stars 15, 24 and 36 at least
}

}  // namespace
