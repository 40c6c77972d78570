// Layouts: the arrangement builder (T-junctions, crossings, fans), its typed errors, the
// ranking, the chord search's results at the index bound, and adjusting a decomposition.
#include "qp/core/topology/layout.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <limits>
#include <map>
#include <random>
#include <set>

#include "mesh_checks.h"
#include "qp/core/catalogue/catalogue.h"
#include "qp/core/choose/choose_layout.h"
#include "qp/core/decompose/decompose.h"
#include "qp/core/explore/explore.h"
#include "qp/core/fill/fill_patch.h"
#include "qp/core/quality/rank.h"
#include "qp/core/select/select_pattern.h"
#include "qp/core/topology/build_topology.h"
#include "solve_patch.h"

namespace {

using qp::ChordEnd;
using qp::DecompositionLayout;
using qp::ErrorCode;

// Each part filled with the paper's default for its sides.
const qp::PartChooser kPaperParts = [](const std::vector<int>& sides, const std::vector<int>&) {
  return *qp::select_default(sides);
};

std::string valid(const std::vector<int>& sides, const qp::Decomposition& d) {
  const auto& t = d.topology;
  return qp::testing::check_patch(sides, t.num_vertices, t.faces, t.corners, t.sides,
                                  t.singularities);
}

// The octagon with sides of 4 (32 boundary vertices; side midpoints 2, 6, ..., 30), cut by a
// chord from the middle of side 0 to the middle of side 4 (6 edges) and by chords from the
// middles of sides 2 and 6 to its vertex 3, from both sides: a crossing.
DecompositionLayout crossing_octagon(bool both = true) {
  DecompositionLayout l;
  l.chords.push_back({ChordEnd::boundary(2), ChordEnd::boundary(18), 6});
  l.chords.push_back({ChordEnd::boundary(10), ChordEnd::on_chord(0, 3, false), 3});
  if (both) l.chords.push_back({ChordEnd::boundary(26), ChordEnd::on_chord(0, 3, true), 3});
  return l;
}

const std::vector<int> kOctagon(8, 4);

TEST(Layout, pattern_face_count_matches_the_built_mesh) {
  std::mt19937 rng(5);
  for (const auto& p : qp::patterns()) {
    for (int it = 0; it < 20; ++it) {
      std::vector<long long> v(p.num_params);
      for (auto& x : v) x = rng() % 5;
      if (p.num_sides == 4 && p.id() == 0) v.resize(2);
      const qp::PatternChoice c{p.id(), 0, v};
      const auto t = qp::build_topology(p, v, 0);
      EXPECT_EQ(qp::pattern_face_count(p.num_sides, c), static_cast<long long>(t.faces.size()))
          << p.key();
    }
  }
}

TEST(Layout, crossing_chords_give_four_pentagons_and_a_regular_crossing) {
  auto d = qp::build_layout(kOctagon, crossing_octagon(), {}, &kPaperParts);
  ASSERT_TRUE(d.ok()) << d.error().message;
  EXPECT_EQ(valid(kOctagon, *d), "");
  ASSERT_EQ(d->parts.size(), 4u);
  for (const auto& part : d->parts) {
    // Each part is [2, 4, 2, 3, 3] read from its smallest corner.
    std::vector<int> twice = part.sides;
    twice.insert(twice.end(), part.sides.begin(), part.sides.end());
    const std::vector<int> want = {2, 4, 2, 3, 3};
    EXPECT_NE(std::search(twice.begin(), twice.end(), want.begin(), want.end()), twice.end())
        << ::testing::PrintToString(part.sides);
  }
  // The crossing is chord 0's vertex 3: boundary 0..31, chord 0's interior 32..36.
  const int crossing = 32 + 3 - 1;
  std::set<int> around;
  for (const auto& f : d->topology.faces) {
    for (int k = 0; k < 4; ++k) {
      if (f[k] == crossing) around.insert(f[(k + 1) % 4]);
    }
  }
  EXPECT_EQ(around.size(), 4u);
  for (const auto& s : d->topology.singularities) EXPECT_NE(s.vertex, crossing);
  // Four pentagons with 5_0: four valence-5 vertices, none on the boundary.
  EXPECT_EQ(d->irregular_count, 4);
  for (const auto& s : d->topology.singularities) {
    EXPECT_EQ(s.valence, 5);
    EXPECT_GE(s.vertex, 32);
  }
  // The chords as mesh vertex ids.
  EXPECT_EQ(d->chords[1].to, crossing);
  EXPECT_EQ(d->chords[2].to, crossing);
}

TEST(Layout, a_t_junction_keeps_its_vertex_regular) {
  auto d = qp::build_layout(kOctagon, crossing_octagon(false), {}, &kPaperParts);
  ASSERT_TRUE(d.ok()) << d.error().message;
  EXPECT_EQ(valid(kOctagon, *d), "");
  ASSERT_EQ(d->parts.size(), 3u);
  const int junction = 32 + 3 - 1;
  for (const auto& s : d->topology.singularities) EXPECT_NE(s.vertex, junction);
  // Parts are listed by their smallest corner: the east pentagon from 2, the west hexagon
  // from 18 ... in their canonical order, each starting at its smallest corner.
  for (const auto& part : d->parts) {
    int smallest = std::numeric_limits<int>::max();
    for (const auto& run : part.boundary) smallest = std::min(smallest, run.front());
    EXPECT_EQ(part.boundary[0].front(), smallest);
  }
}

TEST(Layout, the_same_layout_rebuilds_the_same_mesh) {
  auto a = qp::build_layout(kOctagon, crossing_octagon(), {}, &kPaperParts);
  ASSERT_TRUE(a.ok());
  auto b = qp::build_layout(kOctagon, a->layout);  // explicit part choices this time
  ASSERT_TRUE(b.ok()) << b.error().message;
  EXPECT_EQ(a->topology.faces, b->topology.faces);
  EXPECT_EQ(a->topology.num_vertices, b->topology.num_vertices);
  auto q = qp::testing::solve_patch(kOctagon, qp::Layout{true, {}, a->layout});
  ASSERT_TRUE(q.ok()) << q.error().message;
  EXPECT_EQ(q->mesh.faces, a->topology.faces);
  EXPECT_TRUE(q->layout.decomposed);
  EXPECT_EQ(q->layout.decomposition, a->layout);
}

std::pair<ErrorCode, std::string> error_of(const std::vector<int>& sides,
                                           const DecompositionLayout& l,
                                           const qp::PartChooser* chooser = &kPaperParts) {
  auto d = qp::build_layout(sides, l, {}, chooser);
  if (d.ok()) return {ErrorCode::kInternal, "ok"};
  return {d.error().code, d.error().field};
}

TEST(Layout, tampered_layouts_get_typed_errors_naming_the_field) {
  using P = std::pair<ErrorCode, std::string>;
  auto l = crossing_octagon();
  l.chords[0].to = ChordEnd::boundary(32);
  EXPECT_EQ(error_of(kOctagon, l), (P{ErrorCode::kInvalidField, "layout.chords[0].to"}));
  l = crossing_octagon();
  l.chords[1].to = ChordEnd::on_chord(1, 1, true);
  EXPECT_EQ(error_of(kOctagon, l), (P{ErrorCode::kInvalidField, "layout.chords[1].to"}));
  l = crossing_octagon();
  l.chords[1].to = ChordEnd::on_chord(0, 6, true);  // chord 0's end, not an interior vertex
  EXPECT_EQ(error_of(kOctagon, l), (P{ErrorCode::kInvalidField, "layout.chords[1].to"}));
  l = crossing_octagon();
  l.chords[2].to.left = false;  // both on the same side of the same vertex
  EXPECT_EQ(error_of(kOctagon, l).first, ErrorCode::kInvalidField);
  l = crossing_octagon();
  l.chords[0].edges = 0;
  EXPECT_EQ(error_of(kOctagon, l), (P{ErrorCode::kInvalidField, "layout.chords[0].edges"}));
  l = crossing_octagon();
  l.chords[1].to.left = true;  // lands on the wrong side: the arrangement is not planar
  l.chords[2].to.left = false;
  EXPECT_EQ(error_of(kOctagon, l), (P{ErrorCode::kInvalidField, "layout.chords"}));
  // Two boundary chords that cross without a shared vertex.
  DecompositionLayout crossing;
  crossing.chords.push_back({ChordEnd::boundary(2), ChordEnd::boundary(18), 6});
  crossing.chords.push_back({ChordEnd::boundary(10), ChordEnd::boundary(26), 6});
  EXPECT_EQ(error_of(kOctagon, crossing), (P{ErrorCode::kInvalidField, "layout.chords"}));
  // A part with an odd total, and one with seven sides.
  DecompositionLayout odd;
  odd.chords.push_back({ChordEnd::boundary(2), ChordEnd::boundary(18), 5});
  EXPECT_EQ(error_of(kOctagon, odd), (P{ErrorCode::kInfeasibleChoice, "layout.chords"}));
  DecompositionLayout seven;
  seven.chords.push_back({ChordEnd::boundary(2), ChordEnd::boundary(6), 2});
  EXPECT_EQ(error_of(kOctagon, seven), (P{ErrorCode::kInfeasibleChoice, "layout.chords"}));
  // Choices: the wrong number, an unknown id, values that do not give the part's sides.
  auto built = qp::build_layout(kOctagon, crossing_octagon(), {}, &kPaperParts);
  ASSERT_TRUE(built.ok());
  auto parts = built->layout;
  parts.parts.pop_back();
  EXPECT_EQ(error_of(kOctagon, parts, nullptr), (P{ErrorCode::kInvalidField, "layout.parts"}));
  parts = built->layout;
  parts.parts[2].id = 9;
  EXPECT_EQ(error_of(kOctagon, parts, nullptr),
            (P{ErrorCode::kInvalidField, "layout.parts[2].id"}));
  parts = built->layout;
  parts.parts[1].variables[0] += 1;
  EXPECT_EQ(error_of(kOctagon, parts, nullptr),
            (P{ErrorCode::kInfeasibleChoice, "layout.parts[1].variables"}));
  parts = built->layout;
  parts.parts[3].permutation = 10;
  EXPECT_EQ(error_of(kOctagon, parts, nullptr),
            (P{ErrorCode::kInvalidField, "layout.parts[3].permutation"}));
}

TEST(Layout, fans_share_a_boundary_vertex_only_between_boundary_chords) {
  const std::vector<int> l(8, 1);
  DecompositionLayout fan;
  fan.chords.push_back({ChordEnd::boundary(0), ChordEnd::boundary(3), 1});
  fan.chords.push_back({ChordEnd::boundary(0), ChordEnd::boundary(5), 1});
  auto d = qp::build_layout(l, fan, {}, &kPaperParts);
  ASSERT_TRUE(d.ok()) << d.error().message;
  EXPECT_EQ(valid(l, *d), "");
  fan.chords.push_back({ChordEnd::boundary(0), ChordEnd::boundary(5), 1});
  EXPECT_EQ(error_of(l, fan).first, ErrorCode::kInvalidField);  // the same chord twice
}

TEST(Rank, compares_valences_then_quality_then_a_fixed_order) {
  auto key = [](std::vector<int> valences) {
    std::vector<qp::Singularity> s;
    for (size_t i = 0; i < valences.size(); ++i) s.push_back({static_cast<int>(i), valences[i]});
    return qp::rank_key(s);
  };
  // One valence-8 vertex loses to four valence-5 ones (an octagon's fan against its N - 4).
  EXPECT_TRUE(qp::rank_before(key({5, 5, 5, 5}), key({8, 5, 3})));
  // Same largest valence: the smaller sum of |v - 4| wins, then the count.
  EXPECT_TRUE(qp::rank_before(key({5, 5}), key({5, 5, 3})));
  EXPECT_TRUE(qp::rank_before(key({6}), key({6, 5, 3})));
  EXPECT_TRUE(qp::rank_before(key({5, 3}), key({6})));  // max valence first
  auto a = key({5}), b = key({5});
  b.min_scaled_jacobian = 0.5;
  EXPECT_TRUE(qp::rank_before(b, a));  // measured before unmeasured
  a.min_scaled_jacobian = 0.7;
  EXPECT_TRUE(qp::rank_before(a, b));
  b.min_scaled_jacobian = 0.7 + 1e-9;  // below the quantum: the fixed order decides
  a.order_by = 1;
  EXPECT_TRUE(qp::rank_before(b, a));
  EXPECT_FALSE(qp::rank_before(a, a));
  auto dec = key({5});
  dec.decomposed = true;
  EXPECT_TRUE(qp::rank_before(key({5}), dec));
}

TEST(ChordSearch, the_regular_octagon_gets_four_interior_valence_5_vertices) {
  auto q = qp::testing::solve_patch(kOctagon);
  ASSERT_TRUE(q.ok());
  ASSERT_EQ(q->singularities.size(), 4u);
  std::set<int> boundary;
  for (const auto& side : q->mesh.sides) boundary.insert(side.begin(), side.end());
  for (const auto& s : q->singularities) {
    EXPECT_EQ(s.valence, 5);
    EXPECT_FALSE(boundary.count(s.vertex)) << "valence-5 vertex on the boundary";
  }
  ASSERT_TRUE(q->quality);
  EXPECT_EQ(q->quality->inverted_quads, 0);
  EXPECT_EQ(q->quality->straight_corners, 0);
}

TEST(ChordSearch, most_random_patches_reach_n_minus_4_valence_5_vertices) {
  std::mt19937 rng(99);
  int at_bound = 0, count = 0;
  for (int it = 0; it < 60; ++it) {
    const int n = 7 + it % 6;
    std::vector<int> l(n);
    int total = 0;
    for (auto& x : l) total += x = 2 + static_cast<int>(rng() % 7);
    if (total % 2) ++l[0];
    auto ranked = qp::ranked_decompositions(l);
    ASSERT_TRUE(ranked.ok() && !ranked->empty());
    const auto& best = ranked->front();
    EXPECT_EQ(valid(l, best.decomposition), "") << ::testing::PrintToString(l);
    ++count;
    at_bound += best.rank.max_valence == 5 && best.rank.irregular == n - 4;
    EXPECT_LE(best.rank.max_valence, 6) << ::testing::PrintToString(l);
  }
  EXPECT_GE(at_bound, count * 9 / 10);
}

TEST(ChordSearch, an_expired_deadline_stops_the_search) {
  qp::PatchRequest opts;
  opts.context.deadline = qp::Deadline(qp::Deadline::Clock::now() - std::chrono::seconds(1));
  auto q = qp::testing::solve_patch(std::vector<int>(16, 6), opts);
  ASSERT_FALSE(q.ok());
  EXPECT_EQ(q.error().code, ErrorCode::kDeadlineExceeded);
  qp::DecomposeOptions dopts;
  dopts.context.deadline = opts.context.deadline;
  auto r = qp::ranked_decompositions(std::vector<int>(9, 2), dopts);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ErrorCode::kDeadlineExceeded);
}

// The current values of a layout's variables by name.
std::map<std::string, long long> values(const std::vector<int>& sides,
                                        const DecompositionLayout& l) {
  const auto c = qp::controls(sides, l);
  std::map<std::string, long long> out;
  for (size_t k = 0; k < c.names.size(); ++k) out[c.names[k]] = c.values[k];
  return out;
}

TEST(LayoutAdjust, every_control_moves_its_variable_and_keeps_the_layout_valid) {
  auto d = qp::build_layout(kOctagon, crossing_octagon(), {}, &kPaperParts);
  ASSERT_TRUE(d.ok());
  const auto layout = d->layout;
  const auto names = qp::layout_variables(kOctagon, layout);
  // 4 parts of 5_0 (5 variables each), 3 chord counts, and the ends: 2, 18, 10, 26 and the
  // crossing, which chord1.to and chord2.to share.
  EXPECT_EQ(names.size(), 20u + 3u + 5u);
  const auto c = qp::controls(kOctagon, layout);
  const auto before = values(kOctagon, layout);
  int moves = 0;
  for (size_t k = 0; k < c.names.size(); ++k) {
    for (auto dir : {qp::Direction::kIncrease, qp::Direction::kDecrease}) {
      const bool allowed = dir == qp::Direction::kIncrease ? c.can_increase[k] : c.can_decrease[k];
      auto next = qp::adjust(kOctagon, layout, c.names[k], dir);
      EXPECT_EQ(next.ok(), allowed) << c.names[k];
      if (!next.ok()) {
        EXPECT_EQ(next.error().code, ErrorCode::kAdjustmentInfeasible);
        continue;
      }
      ++moves;
      auto rebuilt = qp::build_layout(kOctagon, *next);
      ASSERT_TRUE(rebuilt.ok()) << rebuilt.error().message;
      EXPECT_EQ(valid(kOctagon, *rebuilt), "");
      const auto after = values(kOctagon, *next);
      if (dir == qp::Direction::kIncrease) {
        EXPECT_GE(after.at(c.names[k]), before.at(c.names[k]) + 1) << c.names[k];
      } else {
        EXPECT_LE(after.at(c.names[k]), before.at(c.names[k]) - 1) << c.names[k];
      }
    }
  }
  EXPECT_GT(moves, 10);
  // Chord 0 longer: the program moves the other chords and parts with it.
  auto longer = qp::adjust(kOctagon, layout, "chord0", qp::Direction::kIncrease);
  ASSERT_TRUE(longer.ok());
  EXPECT_GT(longer->chords[0].edges, 6);
}

TEST(LayoutAdjust, unknown_names_and_impossible_moves_are_typed) {
  auto d = qp::build_layout(kOctagon, crossing_octagon(), {}, &kPaperParts);
  ASSERT_TRUE(d.ok());
  auto bad = qp::adjust(kOctagon, d->layout, "part9.x", qp::Direction::kIncrease);
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().code, ErrorCode::kUnknownVariable);
  EXPECT_EQ(bad.error().field, "variable");
  auto t = qp::transfer(kOctagon, d->layout, "part0.p0", "part1.p0");
  ASSERT_FALSE(t.ok());
  EXPECT_EQ(t.error().code, ErrorCode::kTransferInfeasible);
  auto u = qp::transfer(kOctagon, d->layout, "part0.p0", "nope");
  ASSERT_FALSE(u.ok());
  EXPECT_EQ(u.error().code, ErrorCode::kUnknownVariable);
}

TEST(LayoutAdjust, works_on_the_searchs_layouts_above_six_sides) {
  for (const auto& l :
       std::vector<std::vector<int>>{std::vector<int>{4, 5, 4, 7, 3, 8, 7},
                                     std::vector<int>{5, 3, 6, 4, 5, 7, 3, 4, 6, 5, 2}}) {
    auto q = qp::testing::solve_patch(l);
    ASSERT_TRUE(q.ok());
    ASSERT_TRUE(q->layout.decomposed);
    const auto c = qp::controls(l, q->layout.decomposition);
    int moves = 0;
    for (size_t k = 0; k < c.names.size() && moves < 6; ++k) {
      if (!c.can_increase[k]) continue;
      auto next = qp::adjust(l, q->layout.decomposition, c.names[k], qp::Direction::kIncrease);
      ASSERT_TRUE(next.ok()) << c.names[k];
      auto again = qp::testing::solve_patch(l, qp::Layout{true, {}, *next});
      ASSERT_TRUE(again.ok()) << again.error().message;
      ++moves;
    }
    EXPECT_GT(moves, 0);
  }
}

}  // namespace
