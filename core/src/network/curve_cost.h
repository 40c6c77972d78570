#pragma once
// The cost of one curve's count in the network counts program (counts.h): integer units, one
// edge of deviation = kUnit, convex in the count.

#include <algorithm>
#include <cstdlib>
#include <limits>

namespace qp::detail {

// One edge of deviation in cost units; targets are rounded to this.
constexpr long long kUnit = 1LL << 20;
constexpr long long kInf = std::numeric_limits<long long>::max() / 8;

// A curve's convex cost over its count x: kUnit |x - t| (t rounded to 1 / kUnit), plus
// anchor_weight |x - anchor| with an earlier count, infinite below 1 or off a fixed count.
struct CurveCost {
  long long target = 0;  // kUnit * t, rounded
  long long anchor = 0;  // 0: none
  long long anchor_weight = 0;
  long long fixed = 0;  // 0: free

  long long value(long long x) const {
    if (x < 1 || (fixed != 0 && x != fixed)) return kInf;
    long long v = std::llabs(kUnit * x - target);
    if (anchor != 0) v += anchor_weight * std::llabs(x - anchor);
    return v;
  }
  // The smallest minimiser over x >= 1 (a kink of the cost, or 1).
  long long best() const {
    if (fixed != 0) return fixed;
    const long long down = std::max(1LL, target / kUnit);
    long long candidates[] = {down, down + 1, anchor != 0 ? anchor : down, 1};
    long long arg = candidates[0];
    for (long long x : candidates) {
      const long long vx = value(x), va = value(arg);
      if (vx < va || (vx == va && x < arg)) arg = x;
    }
    return arg;
  }
  // The best count >= lo of parity q (0 even, 1 odd), or 0 when there is none. The cost is
  // convex, so its minimiser over x >= lo is max(best(), lo) and the best of a parity is that
  // point or one of its two neighbours.
  long long best_with_parity(int q, long long lo) const {
    if (fixed != 0) return fixed >= lo && fixed % 2 == q ? fixed : 0;
    const long long m = std::max(best(), lo);
    if (m % 2 == q) return m;
    const long long below = m - 1 >= lo ? m - 1 : 0;
    const long long above = m + 1;
    if (below == 0) return above;
    return value(below) <= value(above) ? below : above;
  }
};

}  // namespace qp::detail
