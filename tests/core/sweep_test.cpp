// The exhaustive sweep: every valid input in the box gets a valid all-quad disk with exactly
// the requested sides and the chosen pattern's irregular count; invalid inputs get their code.
// Inputs with total <= 40 also get the default positions, checked for positive area, no reflex
// corner and no fold in the quality report.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "mesh_checks.h"
#include "qp/core/catalogue/catalogue.h"
#include "qp/core/fill/fill_patch.h"
#include "qp/core/select/select_pattern.h"
#include "side_box.h"
#include "solve_patch.h"

namespace {

void for_each_input(int n, int max_side, const std::function<void(const std::vector<int>&)>& fn) {
  std::vector<int> l(n, 1);
  while (true) {
    fn(l);
    if (!qp::testing::next_in_box(l, max_side)) return;
  }
}

struct GeometryStats {
  long long quads = 0;
  long long non_convex = 0;  // a corner with scaled Jacobian below +1e-9 (straight or reflex)
  long long flipped = 0;     // non-positive signed area
  long long reflex = 0;      // a corner with scaled Jacobian below -1e-9
  long long free_poor = 0;   // inputs with a poor quad the boundary does not explain
};

void check_geometry(const qp::QuadMesh& mesh, GeometryStats& stats) {
  for (const auto& q : mesh.faces) {
    ++stats.quads;
    double area = 0, min_jac = 1;
    for (int k = 0; k < 4; ++k) {
      const auto& a = mesh.vertices[q[k]];
      const auto& b = mesh.vertices[q[(k + 1) % 4]];
      const auto& prev = mesh.vertices[q[(k + 3) % 4]];
      area += a[0] * b[1] - b[0] * a[1];
      const double ux = b[0] - a[0], uy = b[1] - a[1], vx = prev[0] - a[0], vy = prev[1] - a[1];
      const double cross = ux * vy - uy * vx;
      const double len = std::hypot(ux, uy) * std::hypot(vx, vy);
      min_jac = std::min(min_jac, len > 0 ? cross / len : -1.0);
    }
    if (area <= 0) ++stats.flipped;
    if (min_jac < 1e-9) ++stats.non_convex;
    if (min_jac < -1e-9) ++stats.reflex;
  }
}

void sweep(int n, int max_side) {
  long long valid = 0, invalid = 0;
  GeometryStats geo;
  std::map<std::string, long long> per_pattern;
  for_each_input(n, max_side, [&](const std::vector<int>& l) {
    long long total = 0;
    for (int x : l) total += x;
    qp::PatchRequest opts;
    opts.positions = total <= 40;
    auto q = qp::testing::solve_patch(l, opts);
    if (total % 2 != 0) {
      ++invalid;
      ASSERT_FALSE(q.ok());
      ASSERT_EQ(q.error().code, qp::ErrorCode::kOddTotal);
      return;
    }
    if (total < 4) {
      ++invalid;
      ASSERT_FALSE(q.ok());
      ASSERT_EQ(q.error().code, qp::ErrorCode::kTooFewEdges);
      return;
    }
    ++valid;
    ASSERT_TRUE(q.ok()) << ::testing::PrintToString(l) << ": " << q.error().message;
    const auto& m = q->mesh;
    const std::string why = qp::testing::check_patch(l, static_cast<int>(m.vertices.size()),
                                                     m.faces, m.corners, m.sides, q->singularities);
    ASSERT_EQ(why, "") << ::testing::PrintToString(l);
    ASSERT_EQ(static_cast<int>(q->singularities.size()), q->pattern->irregular_count())
        << ::testing::PrintToString(l);
    ASSERT_EQ(q->irregular_count, q->pattern->irregular_count());
    ++per_pattern[q->pattern->key()];
    if (opts.positions) {
      GeometryStats before = geo;
      check_geometry(m, geo);
      ASSERT_EQ(geo.flipped, before.flipped) << "flipped quad for " << ::testing::PrintToString(l);
      ASSERT_EQ(geo.reflex, before.reflex) << "reflex corner for " << ::testing::PrintToString(l);
      // The default positions are fold-free as the quality report counts folds too.
      ASSERT_TRUE(q->quality.has_value());
      ASSERT_EQ(q->quality->inverted_quads, 0) << ::testing::PrintToString(l);
      geo.free_poor += q->quality->free_poor_quads > 0;
    }
  });
  std::string patterns;
  for (const auto& [k, c] : per_pattern) patterns += " " + k + ":" + std::to_string(c);
  std::cout << "N=" << n << " sides<=" << max_side << ": " << valid << " valid, " << invalid
            << " invalid;" << patterns << "; positioned quads " << geo.quads
            << ", with a straight corner " << geo.non_convex << ", flipped " << geo.flipped
            << ", reflex " << geo.reflex << "; inputs with a free poor quad " << geo.free_poor
            << "\n";
  EXPECT_GT(valid, 0);
}

TEST(ExhaustiveSweep, two_sides_up_to_40) { sweep(2, 40); }
TEST(ExhaustiveSweep, three_sides_up_to_20) { sweep(3, 20); }
TEST(ExhaustiveSweep, four_sides_up_to_12) { sweep(4, 12); }
TEST(ExhaustiveSweep, five_sides_up_to_8) { sweep(5, 8); }
TEST(ExhaustiveSweep, six_sides_up_to_6) { sweep(6, 6); }

TEST(InputValidation, invalid_inputs_get_their_codes) {
  auto code = [](std::vector<int> l, qp::Limits lim = {}) {
    auto err = qp::validate_sides(l, lim);
    return !err ? std::string("ok") : std::to_string(static_cast<int>(err->code));
  };
  auto c = [](qp::ErrorCode e) { return std::to_string(static_cast<int>(e)); };
  EXPECT_EQ(code({1, 1}), c(qp::ErrorCode::kTooFewEdges));
  EXPECT_EQ(code({3, 1}), "ok");
  EXPECT_EQ(code({2, 2}), "ok");
  EXPECT_EQ(code({3}), c(qp::ErrorCode::kUnsupportedSides));
  EXPECT_EQ(code({}), c(qp::ErrorCode::kUnsupportedSides));
  EXPECT_EQ(code(std::vector<int>(17, 2)), c(qp::ErrorCode::kUnsupportedSides));  // default cap 16
  EXPECT_EQ(code({0, 2, 2}), c(qp::ErrorCode::kSideTooSmall));
  EXPECT_EQ(code({-3, 2, 5}), c(qp::ErrorCode::kSideTooSmall));
  EXPECT_EQ(code({1, 2, 2}), c(qp::ErrorCode::kOddTotal));
  qp::Limits small;
  small.max_total = 10;
  EXPECT_EQ(code({6, 6}, small), c(qp::ErrorCode::kTooLarge));
  EXPECT_EQ(code({5, 5}, small), "ok");
  // Every side bad in the sweep box: zero sides anywhere.
  for (int n = 2; n <= 6; ++n) {
    for (int i = 0; i < n; ++i) {
      std::vector<int> l(n, 2);
      l[i] = 0;
      EXPECT_EQ(code(l), c(qp::ErrorCode::kSideTooSmall));
    }
  }
}

}  // namespace
