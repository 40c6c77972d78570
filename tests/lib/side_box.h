// Test helper: walking every side list of a box [1, max_side]^n.
#pragma once

#include <vector>

namespace qp::testing {

/// Steps `l` to the next side list with entries in [1, max_side] (odometer order, entries
/// before `first` held fixed); returns false, with `l` back at all ones, after the last.
inline bool next_in_box(std::vector<int>& l, int max_side, int first = 0) {
  const int n = static_cast<int>(l.size());
  int i = first;
  while (i < n && l[i] == max_side) l[i++] = 1;
  if (i == n) return false;
  ++l[i];
  return true;
}

}  // namespace qp::testing
