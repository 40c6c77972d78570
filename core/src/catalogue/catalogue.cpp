// Catalogue engine: derives each pattern's constraint columns, constant vector and parameter
// polychords from its base faces and seed edges. OpenMesh is used here to walk the base mesh.
#include "qp/core/catalogue/catalogue.h"

#include <OpenMesh/Core/Mesh/PolyMesh_ArrayKernelT.hh>
#include <algorithm>
#include <map>
#include <stdexcept>

namespace qp {
namespace {

using BaseMesh = OpenMesh::PolyMesh_ArrayKernelT<>;

[[noreturn]] void fail(const PatternData& d, const std::string& what) {
  throw std::logic_error("catalogue pattern " + d.key + ": " + what);
}

int padding_side_of(const std::string& name, int n) {
  if (name.size() >= 2 && name[0] == 'p') {
    int side = std::stoi(name.substr(1));
    if (side >= 0 && side < n) return side;
  }
  return -1;
}

}  // namespace

int Pattern::parameter_index(std::string_view name) const {
  for (int i = 0; i < num_params; ++i) {
    if (data.parameters[i] == name) return i;
  }
  return -1;
}

Pattern derive_pattern(const PatternData& d) {
  Pattern p;
  p.data = d;
  const int n = d.num_sides;
  p.num_sides = n;
  p.num_params = static_cast<int>(d.parameters.size());
  if (static_cast<int>(d.seeds.size()) != p.num_params) fail(d, "seed list size");

  BaseMesh mesh;
  std::vector<BaseMesh::VertexHandle> vh;
  for (size_t i = 0; i < d.labels.size(); ++i)
    vh.push_back(mesh.add_vertex(BaseMesh::Point(0, 0, 0)));
  for (const auto& f : d.faces) {
    std::vector<BaseMesh::VertexHandle> fv = {vh[f[0]], vh[f[1]], vh[f[2]], vh[f[3]]};
    if (!mesh.add_face(fv).is_valid())
      fail(d, "face cannot be added (non-manifold or misoriented)");
  }

  // Base edges in our own numbering: the OpenMesh edge index, endpoints lower label first.
  p.edges.resize(mesh.n_edges());
  for (auto e : mesh.edges()) {
    int a = e.v0().idx(), b = e.v1().idx();
    p.edges[e.idx()] = {std::min(a, b), std::max(a, b)};
  }
  p.face_edges.resize(d.faces.size());
  for (size_t f = 0; f < d.faces.size(); ++f) {
    for (int k = 0; k < 4; ++k) {
      auto h = mesh.find_halfedge(vh[d.faces[f][k]], vh[d.faces[f][(k + 1) % 4]]);
      if (!h.is_valid()) fail(d, "face edge missing");
      p.face_edges[f][k] = mesh.edge_handle(h).idx();
    }
  }

  // Sides: walk the boundary counter-clockwise (interior halfedges whose opposite is boundary).
  std::map<int, int> boundary_edge_side;
  p.side_labels.assign(n, {});
  p.constant.assign(n, 0);
  for (int i = 0; i < n; ++i) {
    int v = i;
    p.side_labels[i].push_back(v);
    const int target = (i + 1) % n;
    for (size_t guard = 0; guard <= d.labels.size(); ++guard) {
      BaseMesh::HalfedgeHandle next;
      for (auto h : mesh.voh_range(vh[v])) {
        if (!mesh.is_boundary(h) && mesh.is_boundary(mesh.opposite_halfedge_handle(h))) next = h;
      }
      if (!next.is_valid()) fail(d, "corner or side vertex not on the boundary");
      boundary_edge_side[mesh.edge_handle(next).idx()] = i;
      ++p.constant[i];
      v = mesh.to_vertex_handle(next).idx();
      p.side_labels[i].push_back(v);
      if (v == target) break;
      if (v < n) fail(d, "side " + std::to_string(i) + " reaches the wrong corner");
    }
    if (p.side_labels[i].back() != target) fail(d, "side walk does not close");
  }

  // Parameters: paddings, and the polychord of every other parameter.
  p.edge_param.assign(p.edges.size(), -1);
  p.padding_side.assign(p.num_params, -1);
  p.end_sides.assign(p.num_params, {-1, -1});
  p.columns.assign(p.num_params, std::vector<int>(n, 0));
  for (int j = 0; j < p.num_params; ++j) {
    const int pad = padding_side_of(d.parameters[j], n);
    if (pad >= 0) {
      p.padding_side[j] = pad;
      p.end_sides[j] = {(pad + n - 1) % n, (pad + 1) % n};
    } else {
      const auto seed = d.seeds[j];
      if (seed[0] < 0) fail(d, "parameter " + d.parameters[j] + " has no seed");
      auto h = mesh.find_halfedge(vh[seed[0]], vh[seed[1]]);
      if (!h.is_valid() || !mesh.is_boundary(h))
        fail(d, "seed of " + d.parameters[j] + " is not a clockwise boundary edge");
      const int first = mesh.edge_handle(h).idx();
      h = mesh.opposite_halfedge_handle(h);
      p.edge_param[first] = j;
      int last = first;
      for (size_t guard = 0; guard <= d.faces.size(); ++guard) {
        auto across = mesh.next_halfedge_handle(mesh.next_halfedge_handle(h));
        const int e = mesh.edge_handle(across).idx();
        if (p.edge_param[e] != -1) fail(d, "polychord of " + d.parameters[j] + " is not simple");
        p.edge_param[e] = j;
        auto opp = mesh.opposite_halfedge_handle(across);
        if (mesh.is_boundary(opp)) {
          last = e;
          break;
        }
        h = opp;
      }
      if (!boundary_edge_side.count(last))
        fail(d, "polychord of " + d.parameters[j] + " does not end");
      p.end_sides[j] = {boundary_edge_side.at(first), boundary_edge_side.at(last)};
    }
    p.columns[j][p.end_sides[j][0]] += 1;
    p.columns[j][p.end_sides[j][1]] += 1;
  }
  return p;
}

const std::vector<Pattern>& patterns() {
  static const std::vector<Pattern> all = [] {
    std::vector<Pattern> out;
    for (const auto& d : catalogue_data()) out.push_back(derive_pattern(d));
    return out;
  }();
  return all;
}

const std::vector<const Pattern*>& patterns_for(int num_sides) {
  static const std::vector<std::vector<const Pattern*>> by_sides = [] {
    std::vector<std::vector<const Pattern*>> out;
    for (const auto& p : patterns()) {
      if (p.num_sides >= static_cast<int>(out.size())) out.resize(p.num_sides + 1);
      out[p.num_sides].push_back(&p);
    }
    for (auto& list : out) {
      std::sort(list.begin(), list.end(), [](auto* a, auto* b) { return a->id() < b->id(); });
    }
    return out;
  }();
  static const std::vector<const Pattern*> none;
  if (num_sides < 0 || num_sides >= static_cast<int>(by_sides.size())) return none;
  return by_sides[num_sides];
}

const Pattern* find_pattern(int num_sides, int id) {
  for (const auto& p : patterns()) {
    if (p.num_sides == num_sides && p.id() == id) return &p;
  }
  return nullptr;
}

std::vector<int> default_selection_order(int num_sides) {
  std::vector<std::pair<int, int>> order;
  for (const auto& p : patterns()) {
    if (p.num_sides == num_sides && p.data.default_order >= 0)
      order.push_back({p.data.default_order, p.id()});
  }
  std::sort(order.begin(), order.end());
  std::vector<int> ids;
  for (auto [pos, id] : order) ids.push_back(id);
  return ids;
}

int permuted_side(int i, int permutation, int n) {
  if (permutation < n) return (i + permutation) % n;
  return n - 1 - ((i + permutation - n) % n);
}

std::vector<int> permute_sides(const std::vector<int>& sides, int permutation) {
  const int n = static_cast<int>(sides.size());
  std::vector<int> out(n);
  for (int i = 0; i < n; ++i) out[i] = sides[permuted_side(i, permutation, n)];
  return out;
}

}  // namespace qp
