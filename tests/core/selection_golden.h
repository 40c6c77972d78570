// Test helper: the answers of the selection layer over fixed boxes of inputs, folded into one
// FNV-1a hash per block, so a small golden file (tests/core/data/selection_golden.txt,
// written by qp_selection_golden) pins every answer of the commit that wrote it.
//
// Three kinds of answers, each as one text line per item (the hash covers the lines):
// - "select": select_default for every valid input of the exhaustive sweep box
//   (tests/core/sweep_test.cpp): pattern id, permutation, variables;
// - "recipe": run_recipe_outcome with the fallback to the equalities, for every pattern
//   (those outside the default order too) and permutation of every valid input of a smaller
//   box: nothing, or the values and whether the fallback gave them;
// - "adjust": adjust of every variable in both directions from the default choice, for every
//   valid input of a small box: the new variables, "infeasible" or "error".
// Blocks are keyed by kind, N and the last side (the outer loop), so a difference points at a
// block; `qp_selection_golden --lines KIND N LAST` prints that block's lines to diff.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "qp/core/catalogue/catalogue.h"
#include "qp/core/explore/explore.h"
#include "qp/core/select/select_pattern.h"
#include "qp/core/topology/build_topology.h"
#include "side_box.h"

namespace qp::testing {

struct GoldenBlock {
  std::string kind;
  int n = 0;
  int last = 0;  ///< the last side of every input of the block
  long long items = 0;
  std::uint64_t hash = 14695981039346656037ULL;

  void add(const std::string& line) {
    for (unsigned char c : line) {
      hash ^= c;
      hash *= 1099511628211ULL;
    }
    hash ^= '\n';
    hash *= 1099511628211ULL;
    ++items;
  }
};

/// The largest side of each box, by N (2..6).
inline int golden_box(const std::string& kind, int n) {
  static const int select_box[] = {0, 0, 40, 20, 12, 8, 6};  // the sweep's box
  static const int recipe_box[] = {0, 0, 12, 9, 6, 4, 4};
  static const int adjust_box[] = {0, 0, 12, 8, 6, 4, 4};
  if (kind == "select") return select_box[n];
  if (kind == "recipe") return recipe_box[n];
  return adjust_box[n];
}

template <class T>
std::string join(const std::vector<T>& v) {
  std::string s;
  for (size_t i = 0; i < v.size(); ++i) {
    if (i) s += ',';
    s += std::to_string(v[i]);
  }
  return s;
}

/// Calls line(text) for every item of block (kind, n, last), in a fixed order.
inline void golden_lines(const std::string& kind, int n, int last,
                         const std::function<void(const std::string&)>& line) {
  const int max_side = golden_box(kind, n);
  std::vector<int> l(n, 1);
  l[n - 1] = last;
  do {
    long long total = 0;
    for (int x : l) total += x;
    if (total % 2 != 0 || total < 4) continue;
    const std::string in = join(l) + ":";
    if (kind == "select") {
      auto c = select_default(l);
      line(in + (c.ok() ? std::to_string(c->id) + " r" + std::to_string(c->permutation) + " " +
                              join(c->variables)
                        : "no pattern"));
    } else if (kind == "recipe") {
      for (const Pattern* p : patterns_for(n)) {
        for (int r = 0; r < 2 * n; ++r) {
          auto o = run_recipe_outcome(*p, permute_sides(l, r), RecipeMode::kFallbackToEqualities);
          line(in + p->key() + " r" + std::to_string(r) + " " +
               (o ? join(o->values) + (o->relaxed ? " relaxed" : "") : "none"));
        }
      }
    } else {
      auto c = select_default(l);
      if (!c.ok()) continue;
      for (int k = 0; k < static_cast<int>(c->variables.size()); ++k) {
        for (Direction d : {Direction::kIncrease, Direction::kDecrease}) {
          auto a = adjust(l, *c, k, d);
          line(in + std::to_string(k) + (d == Direction::kIncrease ? "+ " : "- ") +
               (a.ok()                                               ? join(a->variables)
                : a.error().code == ErrorCode::kAdjustmentInfeasible ? "infeasible"
                                                                     : "error"));
        }
      }
    }
  } while (next_in_box(l, max_side, 0) && l[n - 1] == last);
}

/// Every block of every kind, hashed.
inline std::vector<GoldenBlock> golden_blocks() {
  std::vector<GoldenBlock> out;
  for (const std::string kind : {"select", "recipe", "adjust"}) {
    for (int n = 2; n <= 6; ++n) {
      for (int last = 1; last <= golden_box(kind, n); ++last) {
        GoldenBlock b;
        b.kind = kind;
        b.n = n;
        b.last = last;
        golden_lines(kind, n, last, [&](const std::string& s) { b.add(s); });
        out.push_back(b);
      }
    }
  }
  return out;
}

}  // namespace qp::testing
