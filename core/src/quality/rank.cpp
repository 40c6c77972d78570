#include "qp/core/quality/rank.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <tuple>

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

bool same_valences(const RankKey& a, const RankKey& b) {
  return std::tie(a.max_valence, a.valence_excess, a.irregular) ==
         std::tie(b.max_valence, b.valence_excess, b.irregular);
}

bool rank_before(const RankKey& a, const RankKey& b) {
  if (!same_valences(a, b)) {
    return std::tie(a.max_valence, a.valence_excess, a.irregular) <
           std::tie(b.max_valence, b.valence_excess, b.irregular);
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
