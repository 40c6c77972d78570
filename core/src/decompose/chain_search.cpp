// The chain search (decompose.h): chords between corners and side midpoints, each region
// touching at most two chords (which may share a corner), scored by a fast estimate (does the
// region's lowest-count pattern fit? solved by elimination, no ILP) plus one per corner that a
// chord ends on; the chords are welded as a layout (layout.cpp traces and welds them), each
// region filled with a catalogue pattern.
#include "decompose/chain_search.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <queue>
#include <set>
#include <stdexcept>
#include <string>
#include <tuple>
#include <unordered_map>

#include "decompose/distinct_meshes.h"
#include "qp/core/catalogue/catalogue.h"
#include "qp/core/geometry/place_vertices.h"
#include "qp/core/select/select_pattern.h"
#include "qp/core/topology/build_topology.h"

namespace qp::detail {
namespace {

// ---------------------------------------------------------------------------------------
// Sub-patch filling.

// Patterns of N sides by increasing irregular count (then id).
std::vector<const Pattern*> by_irregular_count(int n) {
  auto ps = patterns_for(n);
  std::stable_sort(ps.begin(), ps.end(), [](const Pattern* a, const Pattern* b) {
    return a->irregular_count() < b->irregular_count();
  });
  return ps;
}

// The paper's default for the region, replaced by a pattern with fewer irregular vertices
// when one fits the equations (its recipe relaxed to A.v = b if needed).
PatternChoice choose_sub_pattern(const std::vector<int>& sides) {
  auto def = select_default(sides);
  if (!def) throw std::logic_error("no catalogue pattern for a sub-patch: " + def.error().message);
  const int n = static_cast<int>(sides.size());
  const int def_count = find_pattern(n, def->id)->irregular_count();
  for (const Pattern* p : by_irregular_count(n)) {
    if (p->irregular_count() >= def_count) break;
    for (int r = 0; r < 2 * n; ++r) {
      if (auto v = run_recipe(*p, permute_sides(sides, r), RecipeMode::kFallbackToEqualities)) {
        return PatternChoice{p->id(), r, std::move(*v)};
      }
    }
  }
  return *def;
}

// One caches sub-pattern choices within a call (no global mutable state).
class SubPatternCache {
 public:
  const PatternChoice& get(const std::vector<int>& sides) {
    auto it = cache_.find(sides);
    if (it == cache_.end()) it = cache_.emplace(sides, choose_sub_pattern(sides)).first;
    return it->second;
  }

 private:
  std::map<std::vector<int>, PatternChoice> cache_;
};

// ---------------------------------------------------------------------------------------
// Welding: the chords as a layout, parts chosen through the cache (layout.cpp traces them).

int ccw_distance(int from, int to, int total) { return ((to - from) % total + total) % total; }

Decomposition build_with_cache(const std::vector<int>& sides, const std::vector<Chord>& chords,
                               SubPatternCache& cache) {
  DecompositionLayout layout;
  for (const auto& c : chords) {
    layout.chords.push_back({ChordEnd::boundary(c.from), ChordEnd::boundary(c.to), c.edges});
  }
  PartChooser chooser = [&](const std::vector<int>& part_sides, const std::vector<int>&) {
    return cache.get(part_sides);
  };
  Limits unlimited;
  unlimited.max_total = std::numeric_limits<int>::max() / 16;
  auto d = build_layout(sides, layout, unlimited, &chooser);
  if (!d) throw std::logic_error("invalid chords: " + d.error().message);
  return std::move(*d);
}

// ---------------------------------------------------------------------------------------
// Fast estimate: is the lowest-count pattern of a region feasible (A.v = b, v >= 0 integer)?
// Its matrix is reduced once; the few free variables are enumerated within their bounds.

class EquationCheck {
 public:
  explicit EquationCheck(const Pattern& p) : p_(p), n_(p.num_sides), m_(p.num_params) {
    // Reduce [A | I] to row echelon form; T maps b to the reduced right-hand side.
    std::vector<std::vector<double>> a(n_, std::vector<double>(m_ + n_, 0.0));
    for (int s = 0; s < n_; ++s) {
      for (int j = 0; j < m_; ++j) a[s][j] = p.columns[j][s];
      a[s][m_ + s] = 1.0;
    }
    int row = 0;
    std::vector<bool> is_pivot(m_, false);
    for (int col = 0; col < m_ && row < n_; ++col) {
      int best = row;
      for (int r = row + 1; r < n_; ++r) {
        if (std::abs(a[r][col]) > std::abs(a[best][col])) best = r;
      }
      if (std::abs(a[best][col]) < 1e-9) continue;
      std::swap(a[row], a[best]);
      const double d = a[row][col];
      for (auto& x : a[row]) x /= d;
      for (int r = 0; r < n_; ++r) {
        if (r == row || std::abs(a[r][col]) < 1e-12) continue;
        const double f = a[r][col];
        for (int c = 0; c < m_ + n_; ++c) a[r][c] -= f * a[row][c];
      }
      pivot_col_.push_back(col);
      is_pivot[col] = true;
      ++row;
    }
    rank_ = row;
    for (int j = 0; j < m_; ++j) {
      if (!is_pivot[j]) free_.push_back(j);
    }
    if (free_.size() > 1 || n_ > 8) throw std::logic_error("fast check supports one free variable");
    reduced_ = std::move(a);
  }

  // b = permuted sides - constant.
  bool feasible(const std::vector<int>& b) const {
    double y[8];
    for (int r = 0; r < n_; ++r) {
      y[r] = 0.0;
      for (int s = 0; s < n_; ++s) y[r] += reduced_[r][m_ + s] * b[s];
    }
    for (int r = rank_; r < n_; ++r) {
      if (std::abs(y[r]) > 1e-6) return false;
    }
    auto integral = [](double v) { return v > -1e-6 && std::abs(v - std::floor(v + 0.5)) < 1e-6; };
    if (free_.empty()) {
      for (int r = 0; r < rank_; ++r) {
        if (!integral(y[r])) return false;
      }
      return true;
    }
    // One free variable x: every pivot is y_r - c_r x >= 0, an interval for x.
    const int f = free_[0];
    double lo = 0.0, hi = std::numeric_limits<double>::max();
    for (int s = 0; s < n_; ++s) {
      const int c = p_.columns[f][s];
      if (c > 0) hi = std::min(hi, static_cast<double>(b[s] / c));
    }
    for (int r = 0; r < rank_; ++r) {
      const double c = reduced_[r][f];
      if (c > 1e-12) {
        hi = std::min(hi, (y[r] + 1e-9) / c);
      } else if (c < -1e-12) {
        lo = std::max(lo, (y[r] - 1e-9) / c);
      } else if (y[r] < -1e-6) {
        return false;
      }
    }
    for (long long x = static_cast<long long>(std::ceil(lo - 1e-9)); x <= hi + 1e-9; ++x) {
      bool ok = true;
      for (int r = 0; r < rank_ && ok; ++r) ok = integral(y[r] - reduced_[r][f] * x);
      if (ok) return true;
    }
    return false;
  }

  bool feasible_any_permutation(const std::vector<int>& sides) const {
    std::vector<int> b(n_);
    for (int r = 0; r < 2 * n_; ++r) {
      bool non_negative = true;
      for (int s = 0; s < n_ && non_negative; ++s) {
        b[s] = sides[permuted_side(s, r, n_)] - p_.constant[s];
        non_negative = b[s] >= 0;
      }
      if (non_negative && feasible(b)) return true;
    }
    return false;
  }

  int irregular_count() const { return p_.irregular_count(); }

 private:
  const Pattern& p_;
  int n_, m_;
  int rank_ = 0;
  std::vector<int> pivot_col_;
  std::vector<int> free_;
  std::vector<std::vector<double>> reduced_;
};

// The lowest-count pattern check for N = 3..6 (derived once, thread-safe).
const std::vector<EquationCheck>& lowest_checks() {
  static const std::vector<EquationCheck> checks = [] {
    std::vector<EquationCheck> out;
    for (int n = 3; n <= 6; ++n) out.emplace_back(*by_irregular_count(n).front());
    return out;
  }();
  return checks;
}

// A region's side lengths (at most six) without allocation.
struct Region {
  std::array<int, 6> len{};
  int size = 0;
  void push(int l) { len[size++] = l; }
  void append(const Region& r) {
    for (int t = 0; t < r.size; ++t) push(r.len[t]);
  }
};

// Estimated irregular count of a region: its lowest-count pattern when that fits, else two
// more (the next patterns of every N have two more irregular vertices). Memoised per call.
class RegionEstimate {
 public:
  RegionEstimate() {
    memo_.reserve(1 << 14);
    raw_memo_.reserve(1 << 16);
  }

  int operator()(const Region& r) {
    // Exact key: the size and six 10-bit lengths, least over rotations and reflections
    // (feasibility over all permutations does not depend on them); longer regions are not
    // memoised.
    bool packed = true;
    unsigned long long raw = static_cast<unsigned long long>(r.size);
    for (int t = 0; t < r.size; ++t) {
      packed = packed && r.len[t] < 1024;
      raw = (raw << 10) | static_cast<unsigned>(r.len[t] & 1023);
    }
    if (packed) {
      auto it = raw_memo_.find(raw);
      if (it != raw_memo_.end()) return it->second;
    }
    unsigned long long key = std::numeric_limits<unsigned long long>::max();
    for (int rot = 0; rot < 2 * r.size && packed; ++rot) {
      unsigned long long k = static_cast<unsigned long long>(r.size);
      for (int t = 0; t < r.size; ++t) {
        k = (k << 10) | static_cast<unsigned>(r.len[permuted_side(t, rot, r.size)]);
      }
      key = std::min(key, k);
    }
    int cost = -1;
    if (packed) {
      auto it = memo_.find(key);
      if (it != memo_.end()) cost = it->second;
    }
    if (cost < 0) {
      const auto& check = lowest_checks()[r.size - 3];
      const std::vector<int> sides(r.len.begin(), r.len.begin() + r.size);
      cost = check.irregular_count() + (check.feasible_any_permutation(sides) ? 0 : 2);
      if (packed) memo_.emplace(key, cost);
    }
    if (packed) raw_memo_.emplace(raw, cost);
    return cost;
  }

 private:
  std::unordered_map<unsigned long long, int> memo_;      // canonical key -> cost
  std::unordered_map<unsigned long long, int> raw_memo_;  // key as given -> cost
};

// ---------------------------------------------------------------------------------------
// Chain search.

struct Point {
  int pos = 0;
  bool corner = false;
};

// Dynamic programme over chains of chords. A state is a chord (i, j, k): from point i to
// point j with k edges, with the boundary arc i -> j (CCW) and everything beyond it already
// cut into regions. The next chord (i2, j2) lies further out: i2 before i, j2 after j; the
// region between them is arc(i2 -> i), chord k, arc(j -> j2), chord k2. States are settled by
// increasing arc length, so one pass suffices.
class ChainSearch {
 public:
  ChainSearch(const std::vector<int>& sides, bool round_up, RegionEstimate& estimate)
      : estimate_(estimate) {
    const int n = static_cast<int>(sides.size());
    for (int i = 0; i < n; ++i) {
      points_.push_back({total_, true});
      if (sides[i] >= 2) points_.push_back({total_ + (sides[i] + (round_up ? 1 : 0)) / 2, false});
      total_ += sides[i];
    }
    // Chord counts near the mean side length (parity picks about half of them per chord).
    const int mean = std::max(1, static_cast<int>(std::lround(double(total_) / n)));
    for (int k = std::max(1, mean - 3); k <= mean + 3; ++k) counts_.push_back(k);
    const int p = static_cast<int>(points_.size());
    arcs_.resize(static_cast<size_t>(p) * p);
    for (int i = 0; i < p; ++i) {
      for (int j = 0; j < p; ++j) {
        if (i == j) continue;
        arcs_[i * p + j] = pieces(i, j);
      }
    }
  }

  // Chains found, each as its chord list, best estimate first.
  std::vector<std::vector<Chord>> run(int wanted) {
    const int p = static_cast<int>(points_.size());
    const int kc = static_cast<int>(counts_.size());
    const int inf = std::numeric_limits<int>::max();
    best_.assign(static_cast<size_t>(p) * p * kc, inf);
    parent_.assign(best_.size(), -1);
    std::vector<std::vector<int>> bucket(total_ + 1);
    for (int i = 0; i < p; ++i) {
      for (int j = 0; j < p; ++j) {
        if (i == j) continue;
        const Region& arc = arc_of(i, j);
        if (arc.size < 2 || arc.size > 5) continue;
        const int len = ccw_distance(points_[i].pos, points_[j].pos, total_);
        for (int k = 0; k < kc; ++k) {
          if ((len + counts_[k]) % 2 != 0) continue;
          Region region = arc;
          region.push(counts_[k]);
          const int s = state(i, j, k);
          best_[s] = estimate_(region) + penalty(i) + penalty(j);
          bucket[len].push_back(s);
        }
      }
    }
    std::vector<std::pair<int, int>> finals;  // (total estimate, state)
    // Costs never decrease along a chain, so once `wanted` chains are complete a state that
    // already costs as much as the worst of them cannot enter the list: prune it.
    std::priority_queue<int> kept;
    for (int len = 0; len <= total_; ++len) {
      for (size_t b = 0; b < bucket[len].size(); ++b) {
        const int s = bucket[len][b];
        const int cost = best_[s];
        const int i = s / (p * kc), j = (s / kc) % p, k = s % kc;
        if (static_cast<int>(kept.size()) >= wanted && cost >= kept.top()) continue;
        // Close the chain: the last region is the chord and the arc j -> i.
        const Region& rest = arc_of(j, i);
        if (rest.size >= 2 && rest.size <= 5) {
          Region region;
          region.push(counts_[k]);
          region.append(rest);
          const int c = cost + estimate_(region);
          finals.push_back({c, s});
          kept.push(c);
          if (static_cast<int>(kept.size()) > wanted) kept.pop();
        }
        // A chord end on a corner may be shared by the next chord (a fan around the corner):
        // then that side of the new region is empty and the corner pays no new penalty.
        const Region none;
        for (int di = points_[i].corner ? 0 : 1; di < p; ++di) {
          const int i2 = (i - di + p) % p;
          if (i2 == j) break;
          const Region& left = di == 0 ? none : arc_of(i2, i);
          if (left.size > 3) break;
          for (int dj = points_[j].corner ? 0 : 1; dj < p; ++dj) {
            if (di == 0 && dj == 0) continue;
            const int j2 = (j + dj) % p;
            if (j2 == i2) break;
            const Region& right = dj == 0 ? none : arc_of(j, j2);
            if (left.size + right.size > 4) break;
            const int len2 = ccw_distance(points_[i2].pos, points_[j2].pos, total_);
            const int base = cost + (di == 0 ? 0 : penalty(i2)) + (dj == 0 ? 0 : penalty(j2));
            Region region = left;
            region.push(counts_[k]);
            region.append(right);
            region.push(0);
            for (int k2 = 0; k2 < kc; ++k2) {
              if ((len2 + counts_[k2]) % 2 != 0) continue;
              region.len[region.size - 1] = counts_[k2];
              const int c = base + estimate_(region);
              const int s2 = state(i2, j2, k2);
              if (static_cast<int>(kept.size()) >= wanted && c >= kept.top()) continue;
              if (c < best_[s2]) {
                if (best_[s2] == inf) bucket[len2].push_back(s2);
                best_[s2] = c;
                parent_[s2] = s;
              }
            }
          }
        }
      }
    }
    std::sort(finals.begin(), finals.end());
    std::vector<std::vector<Chord>> out;
    for (const auto& [cost, s] : finals) {
      if (static_cast<int>(out.size()) >= wanted) break;
      std::vector<Chord> chords;
      for (int t = s; t >= 0; t = parent_[t]) {
        const int i = t / (p * kc), j = (t / kc) % p, k = t % kc;
        chords.push_back({points_[i].pos, points_[j].pos, counts_[k]});
      }
      out.push_back(std::move(chords));
    }
    return out;
  }

 private:
  int state(int i, int j, int k) const {
    return (i * static_cast<int>(points_.size()) + j) * static_cast<int>(counts_.size()) + k;
  }
  int penalty(int i) const { return points_[i].corner ? 1 : 0; }
  const Region& arc_of(int i, int j) const { return arcs_[i * points_.size() + j]; }

  // Side lengths of the boundary from point i to point j (CCW), split at corners; size 6
  // (and no lengths) when it has more than five pieces.
  Region pieces(int i, int j) const {
    const int p = static_cast<int>(points_.size());
    Region out;
    int start = points_[i].pos;
    for (int t = (i + 1) % p;; t = (t + 1) % p) {
      if (points_[t].corner || t == j) {
        if (out.size == 5) {
          out.size = 6;
          return out;
        }
        out.push(ccw_distance(start, points_[t].pos, total_));
        start = points_[t].pos;
      }
      if (t == j) return out;
    }
  }

  RegionEstimate& estimate_;
  std::vector<Point> points_;
  std::vector<int> counts_;
  int total_ = 0;
  std::vector<Region> arcs_;
  std::vector<int> best_;
  std::vector<int> parent_;
};

// Spread of quad areas (coefficient of variation) with the default boundary; lower = more even.
double area_spread(const Decomposition& d) {
  auto boundary = boundary_positions(d.sides, BoundarySpec{});
  const auto pos = place_vertices(d.topology, *boundary);
  double sum = 0, sum2 = 0;
  for (const auto& q : d.topology.faces) {
    double a = 0;
    for (int k = 0; k < 4; ++k) {
      const auto& u = pos[q[k]];
      const auto& w = pos[q[(k + 1) % 4]];
      a += u[0] * w[1] - w[0] * u[1];
    }
    a *= 0.5;
    sum += a;
    sum2 += a * a;
  }
  const double nf = static_cast<double>(d.topology.faces.size());
  const double mean = sum / nf;
  return std::sqrt(std::max(0.0, sum2 / nf - mean * mean)) / std::abs(mean);
}

}  // namespace

std::vector<Chord> corner_fan_chords(const std::vector<int>& sides) {
  const int n = static_cast<int>(sides.size());
  std::vector<int> pos(n + 1, 0);
  for (int i = 0; i < n; ++i) pos[i + 1] = pos[i] + sides[i];
  std::vector<Chord> chords;
  // The j-th chord runs from corner 0 to corner 2j+1 while more than six sides remain.
  for (int j = 1; n - 2 * j >= 4 && n - 2 * (j - 1) > 6; ++j) {
    const int to = 2 * j + 1;
    int k = sides[2 * j - 1];
    if ((pos[to] + k) % 2 != 0) ++k;
    chords.push_back({0, pos[to], k});
  }
  return chords;
}

Decomposition weld_chords(const std::vector<int>& sides, const std::vector<Chord>& chords) {
  SubPatternCache cache;
  return build_with_cache(sides, chords, cache);
}

Result<std::vector<Decomposition>> chain_search(const std::vector<int>& sides, int candidates,
                                                const Deadline& deadline) {
  const int n = static_cast<int>(sides.size());
  std::vector<Decomposition> built;
  if (n < 3) return built;
  SubPatternCache cache;
  RegionEstimate estimate;
  std::set<std::vector<Chord>> tried;
  auto add = [&](const std::vector<Chord>& chords, bool corner_fan) {
    if (chords.empty() || !tried.insert(chords).second) return;
    built.push_back(build_with_cache(sides, chords, cache));
    built.back().corner_fan = corner_fan;
  };
  if (n >= 5) add(corner_fan_chords(sides), true);
  bool odd_side = false;
  for (int l : sides) odd_side = odd_side || l % 2 != 0;
  for (bool round_up : {false, true}) {
    if (round_up && !odd_side) break;
    if (deadline.expired()) return deadline_error("decomposition search");
    for (const auto& chords : ChainSearch(sides, round_up, estimate).run(candidates)) {
      if (deadline.expired()) return deadline_error("decomposition search");
      add(chords, false);
    }
  }
  // Rank by the true count, then faces, then evenness (computed only where it decides).
  std::stable_sort(built.begin(), built.end(), [](const Decomposition& a, const Decomposition& b) {
    return std::make_tuple(a.irregular_count, a.topology.faces.size()) <
           std::make_tuple(b.irregular_count, b.topology.faces.size());
  });
  if (built.size() >= 2 && built[0].irregular_count == built[1].irregular_count &&
      built[0].topology.faces.size() == built[1].topology.faces.size()) {
    size_t tied = 1;
    while (tied < built.size() && built[tied].irregular_count == built[0].irregular_count &&
           built[tied].topology.faces.size() == built[0].topology.faces.size()) {
      ++tied;
    }
    std::vector<std::pair<double, size_t>> spread;
    for (size_t t = 0; t < tied; ++t) spread.push_back({area_spread(built[t]), t});
    std::stable_sort(spread.begin(), spread.end());
    std::vector<Decomposition> head;
    for (const auto& [s, t] : spread) head.push_back(std::move(built[t]));
    std::move(head.begin(), head.end(), built.begin());
  }
  // Distinct meshes only (the canonical keys only where the cheap signature coincides).
  std::vector<Decomposition> out;
  DistinctMeshes seen;
  for (auto& d : built) {
    if (!seen.add(d.topology, static_cast<int>(out.size()),
                  [&](int id) -> const Topology& { return out[id].topology; })) {
      continue;
    }
    out.push_back(std::move(d));
  }
  return out;
}

}  // namespace qp::detail
