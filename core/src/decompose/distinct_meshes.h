#pragma once
// Internal: tells whether a mesh was seen before. Identical meshes share (vertex count, face
// count, sorted valences); canonical keys (build_topology.h), the costly part on large meshes, are
// only computed among meshes that share that signature.

#include <algorithm>
#include <map>
#include <vector>

#include "qp/core/topology/build_topology.h"
#include "qp/core/types.h"

namespace qp::detail {

class DistinctMeshes {
 public:
  /// True when no mesh identical to `t` was added before; then `t` is recorded as entry `id`.
  /// `topology_of(id)` gives an earlier entry's mesh (the caller keeps them).
  template <class Lookup>
  bool add(const Topology& t, int id, Lookup topology_of) {
    auto& group = groups_[signature(t)];
    if (group.empty()) {
      group.push_back({id, {}});
      return true;
    }
    auto key = canonical_key(t.num_vertices, t.faces, t.corners, t.sides);
    for (auto& seen : group) {
      if (seen.key.empty()) {
        const Topology& s = topology_of(seen.id);
        seen.key = canonical_key(s.num_vertices, s.faces, s.corners, s.sides);
      }
      if (seen.key == key) return false;
    }
    group.push_back({id, std::move(key)});
    return true;
  }

  /// Records `t` as entry `id` without comparing: the caller knows it differs from every mesh
  /// added so far (e.g. one of a list already made distinct).
  void add_distinct(const Topology& t, int id) { groups_[signature(t)].push_back({id, {}}); }

 private:
  static std::vector<int> signature(const Topology& t) {
    std::vector<int> out{t.num_vertices, static_cast<int>(t.faces.size())};
    for (const auto& s : t.singularities) out.push_back(s.valence);
    std::sort(out.begin() + 2, out.end());
    return out;
  }

  struct Seen {
    int id;
    std::vector<int> key;  // computed once a second mesh shares the signature
  };
  std::map<std::vector<int>, std::vector<Seen>> groups_;
};

}  // namespace qp::detail
