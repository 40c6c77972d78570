// Internal to qp_core: measuring candidate layouts for the ranking (decompose.cpp,
// choose_layout.cpp), with the positions the result would have.
#pragma once

#include <algorithm>
#include <cstddef>
#include <optional>
#include <utility>
#include <vector>

#include "qp/core/geometry/place_vertices.h"
#include "qp/core/quality/quality.h"
#include "qp/core/quality/rank.h"
#include "qp/core/result.h"
#include "qp/core/types.h"

namespace qp {

/// When the best layout folds on the requested boundary, at most this many more are measured
/// for one that does not.
inline constexpr size_t kFoldFreeTries = 24;

/// The quality of topology `t` with positions on `boundary` placed as the result would have
/// them (`options`: the request's context). Errors: kDeadlineExceeded.
inline Result<QualityReport> measure_layout(const Topology& t, const std::vector<Vec3>& boundary,
                                            const PositionOptions& options) {
  auto pos = place_vertices(t, boundary, options);
  if (!pos) return pos.error();
  return measure_quality(QuadMesh{std::move(*pos), t.faces, t.corners, t.sides});
}

/// Positions for the ranking's quality criterion, placed while a budget of quads lasts
/// (positions cost time on large patches; beyond it the fixed order decides).
class TieMeasure {
 public:
  /// Quads measured at most, over all the layouts of one ranking.
  static constexpr long long kBudget = 60000;

  /// `boundary`: the requested boundary's positions (kept by reference); `context`: the
  /// request's (geometry, threads, deadline).
  TieMeasure(const std::vector<Vec3>& boundary, const Context& context)
      : boundary_(boundary), positions_{context} {}

  /// Takes `faces` quads from the budget; false once it is spent.
  bool spend(long long faces) {
    budget_ -= faces;
    return budget_ >= 0;
  }

  /// Measures `t` into `quality` and the quality fields of `rank`; false when the positions
  /// stopped at the deadline.
  bool measure(const Topology& t, std::optional<QualityReport>& quality, RankKey& rank) const {
    auto q = measure_layout(t, boundary_, positions_);
    if (!q) return false;
    quality = *q;
    rank.min_scaled_jacobian = q->min_scaled_jacobian;
    rank.mean_scaled_jacobian = q->mean_scaled_jacobian;
    return true;
  }

 private:
  const std::vector<Vec3>& boundary_;
  PositionOptions positions_;
  long long budget_ = kBudget;
};

/// No fold where a layout avoids it: when `ranked[0]` was measured and folds (a chord or edge
/// across a notch of a non-convex boundary), the first entry down the list whose positions do
/// not fold goes first; the others keep their order. `measure(k)` sets `ranked[k].quality` and
/// returns false to stop looking (budget, deadline). Entries have `std::optional<QualityReport>
/// quality`.
template <class Entry, class Measure>
void move_first_fold_free_to_front(std::vector<Entry>& ranked, Measure&& measure) {
  if (ranked.empty() || !ranked[0].quality || ranked[0].quality->inverted_quads == 0) return;
  for (size_t k = 1; k < ranked.size() && k <= kFoldFreeTries; ++k) {
    if (!ranked[k].quality && !measure(k)) return;
    if (ranked[k].quality->inverted_quads == 0) {
      std::rotate(ranked.begin(), ranked.begin() + static_cast<std::ptrdiff_t>(k),
                  ranked.begin() + static_cast<std::ptrdiff_t>(k) + 1);
      return;
    }
  }
}

}  // namespace qp
