#include "qp/core/quality/rank.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <tuple>
#include <vector>

namespace qp {

RankKey rank_key(const std::vector<Singularity>& singularities) {
  RankKey k;
  for (const auto& s : singularities) {
    k.max_valence = std::max(k.max_valence, s.valence);
    k.valence_excess += std::abs(s.valence - 4);
  }
  k.irregular = static_cast<int>(singularities.size());
  return k;
}

RankKey rank_key(const Topology& topology) {
  RankKey k = rank_key(topology.singularities);
  k.side_singularities = side_singularities(topology);
  return k;
}

int side_singularities(const Topology& topology) {
  return side_singularities(topology.num_vertices, topology.sides, topology.singularities);
}

int side_singularities(int num_vertices, const std::vector<std::vector<int>>& sides,
                       const std::vector<Singularity>& singularities) {
  std::vector<char> inside_side(num_vertices, 0);
  for (const auto& side : sides) {
    for (size_t k = 1; k + 1 < side.size(); ++k) inside_side[side[k]] = 1;
  }
  int count = 0;
  for (const auto& s : singularities) count += inside_side[s.vertex];
  return count;
}

bool same_valences(const RankKey& a, const RankKey& b) {
  return std::tie(a.max_valence, a.valence_excess, a.irregular) ==
         std::tie(b.max_valence, b.valence_excess, b.irregular);
}

bool same_counts(const RankKey& a, const RankKey& b) {
  return same_valences(a, b) && a.side_singularities == b.side_singularities;
}

bool rank_before(const RankKey& a, const RankKey& b) {
  if (!same_counts(a, b)) {
    return std::tie(a.max_valence, a.valence_excess, a.irregular, a.side_singularities) <
           std::tie(b.max_valence, b.valence_excess, b.irregular, b.side_singularities);
  }
  // Measured before unmeasured; then the larger minimum, quantised so that rounding noise
  // never overrides the fixed order (and the order stays transitive).
  if (a.min_scaled_jacobian.has_value() != b.min_scaled_jacobian.has_value()) {
    return a.min_scaled_jacobian.has_value();
  }
  if (a.min_scaled_jacobian) {
    const long long qa = std::llround(*a.min_scaled_jacobian * 1e6);
    const long long qb = std::llround(*b.min_scaled_jacobian * 1e6);
    if (qa != qb) return qa > qb;
    const long long ma = std::llround(a.mean_scaled_jacobian * 1e6);
    const long long mb = std::llround(b.mean_scaled_jacobian * 1e6);
    if (ma != mb) return ma > mb;
  }
  return std::tie(a.decomposed, a.order_by, a.then_by) <
         std::tie(b.decomposed, b.order_by, b.then_by);
}

}  // namespace qp
