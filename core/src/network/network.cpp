// Patch networks (network.h): curves and their counts, then every patch through solve() and
// one welded mesh.
#include "qp/core/network/network.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <map>
#include <mutex>
#include <string>
#include <unordered_map>

#include "qp/core/choose/choose_layout.h"
#include "qp/core/solve.h"

namespace qp {
namespace {

std::string indexed(const char* name, std::size_t i) {
  return std::string(name) + "[" + std::to_string(i) + "]";
}

Error invalid(const std::string& field, const std::string& what) {
  return make_error(ErrorCode::kInvalidField, field + " " + what, field);
}

bool finite(const Vec3& p) {
  return std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]);
}

double distance(const Vec3& a, const Vec3& b) {
  return std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
                   (a[2] - b[2]) * (a[2] - b[2]));
}

unsigned long long key_of(int a, int b) {
  if (a > b) std::swap(a, b);
  return (static_cast<unsigned long long>(static_cast<unsigned>(a)) << 32) |
         static_cast<unsigned>(b);
}

// `count + 1` points along the polyline at equal arc length, its ends exactly.
void sample(const std::vector<Vec3>& line, double length, int count, std::vector<Vec3>& out) {
  out.clear();
  out.push_back(line.front());
  std::size_t seg = 0;
  double walked = 0;  // arc length at the start of segment `seg`
  for (int k = 1; k < count; ++k) {
    const double s = length * k / count;
    while (seg + 2 < line.size() && walked + distance(line[seg], line[seg + 1]) < s) {
      walked += distance(line[seg], line[seg + 1]);
      ++seg;
    }
    const double d = distance(line[seg], line[seg + 1]);
    const double u = d > 0 ? std::clamp((s - walked) / d, 0.0, 1.0) : 0.0;
    const Vec3& a = line[seg];
    const Vec3& b = line[seg + 1];
    out.push_back({a[0] + u * (b[0] - a[0]), a[1] + u * (b[1] - a[1]), a[2] + u * (b[2] - a[2])});
  }
  out.push_back(line.back());
}

// Faces a patch of n sides and `total` edges is expected to have (a little above the
// catalogue's defaults and the decompositions).
double expected_faces(int n, long long total) {
  return 0.25 * static_cast<double>(total) * static_cast<double>(total) /
         std::pow(static_cast<double>(n), 0.8);
}

// Per side, per vertex strictly inside the side: the faces there minus 2 (0 where the side
// meets the patch's quads regularly; -1 a straight corner, +1 a singularity on the side).
std::vector<std::vector<int>> side_defects(const QuadMesh& m) {
  std::vector<int> faces(m.vertices.size(), 0);
  for (const Quad& f : m.faces) {
    for (int k = 0; k < face_size(f); ++k) ++faces[f[k]];
  }
  std::vector<std::vector<int>> out(m.sides.size());
  for (std::size_t i = 0; i < m.sides.size(); ++i) {
    const auto& ids = m.sides[i];
    for (std::size_t k = 1; k + 1 < ids.size(); ++k) out[i].push_back(faces[ids[k]] - 2);
  }
  return out;
}

// The largest valence (faces) of a vertex off the patch's boundary.
int interior_max_valence(const QuadMesh& m) {
  std::vector<int> faces(m.vertices.size(), 0);
  std::vector<char> boundary(m.vertices.size(), 0);
  for (const auto& side : m.sides) {
    for (int v : side) boundary[v] = 1;
  }
  for (const Quad& f : m.faces) {
    for (int k = 0; k < face_size(f); ++k) ++faces[f[k]];
  }
  int most = 0;
  for (std::size_t v = 0; v < faces.size(); ++v) {
    if (!boundary[v]) most = std::max(most, faces[v]);
  }
  return most;
}

}  // namespace

Result<NetworkGraph> build_network(const NetworkRequest& request) {
  const int num_vertices = static_cast<int>(request.vertices.size());
  const int num_patches = static_cast<int>(request.patches.size());
  if (!(std::isfinite(request.edge_length) && request.edge_length > 0)) {
    return invalid("edge_length", "must be a positive number");
  }
  for (int v = 0; v < num_vertices; ++v) {
    if (!finite(request.vertices[v])) return invalid(indexed("vertices", v), "must be finite");
  }
  if (num_patches == 0) return invalid("patches", "must hold at least one patch");
  if (num_patches > request.limits.max_patches) {
    return make_error(ErrorCode::kTooLarge,
                      "the network has " + std::to_string(num_patches) + " patches; the limit is " +
                          std::to_string(request.limits.max_patches),
                      "patches");
  }
  if (!request.patch_curves.empty() && request.patch_curves.size() != request.patches.size()) {
    return invalid("patch_curves", "must hold one list per patch");
  }
  NetworkGraph g;
  // Explicit curves first, in their order.
  std::unordered_map<unsigned long long, std::vector<int>> by_ends;
  by_ends.reserve(request.patches.size() * 3);
  for (std::size_t i = 0; i < request.curves.size(); ++i) {
    const NetworkCurve& c = request.curves[i];
    const std::string field = indexed("curves", i);
    for (int e : c.ends) {
      if (e < 0 || e >= num_vertices) return invalid(field + ".ends", "must be vertex indices");
    }
    if (c.ends[0] == c.ends[1]) return invalid(field + ".ends", "must be two different vertices");
    for (std::size_t k = 0; k < c.points.size(); ++k) {
      if (!finite(c.points[k])) return invalid(field + ".points", "must be finite");
    }
    NetworkCurveInfo info;
    info.ends = c.ends;
    g.curves.push_back(info);
    by_ends[key_of(c.ends[0], c.ends[1])].push_back(static_cast<int>(i));
  }
  const int explicit_curves = static_cast<int>(g.curves.size());
  const int max_sides = request.context.limits.max_sides;
  const int min_sides = request.context.limits.min_sides;
  g.sides.resize(num_patches);
  std::vector<int> seen(num_vertices, -1);
  for (int p = 0; p < num_patches; ++p) {
    const auto& corners = request.patches[p];
    const std::string field = indexed("patches", p);
    const int n = static_cast<int>(corners.size());
    if (n < min_sides || n > max_sides) {
      return make_error(ErrorCode::kUnsupportedSides,
                        field + " has " + std::to_string(n) + " corners; a patch needs " +
                            std::to_string(min_sides) + " to " + std::to_string(max_sides),
                        field);
    }
    for (int k = 0; k < n; ++k) {
      const int v = corners[k];
      if (v < 0 || v >= num_vertices) {
        return invalid(indexed(field.c_str(), k),
                       "is not a vertex index (0.." + std::to_string(num_vertices - 1) + ")");
      }
      if (seen[v] == p) return invalid(field, "repeats vertex " + std::to_string(v));
      seen[v] = p;
    }
    const std::vector<int>* named =
        request.patch_curves.empty() ? nullptr : &request.patch_curves[p];
    if (named && static_cast<int>(named->size()) != n) {
      return invalid(indexed("patch_curves", p), "must name one curve (or -1) per side");
    }
    for (int i = 0; i < n; ++i) {
      const int a = corners[i], b = corners[(i + 1) % n];
      const std::string side = field + " side " + std::to_string(i) + " (" + std::to_string(a) +
                               "-" + std::to_string(b) + ")";
      int c = -1;
      if (named && (*named)[i] >= 0) {
        c = (*named)[i];
        if (c >= explicit_curves ||
            key_of(a, b) != key_of(g.curves[c].ends[0], g.curves[c].ends[1])) {
          return invalid(indexed("patch_curves", p),
                         "names curve " + std::to_string(c) + ", which does not join " +
                             std::to_string(a) + " and " + std::to_string(b));
        }
      } else {
        auto it = by_ends.find(key_of(a, b));
        if (it == by_ends.end()) {
          NetworkCurveInfo info;
          info.ends = {a, b};
          c = static_cast<int>(g.curves.size());
          g.curves.push_back(info);
          by_ends.emplace(key_of(a, b), std::vector<int>{c});
        } else if (it->second.size() > 1) {
          return invalid(field, ": " + std::to_string(it->second.size()) + " curves join " +
                                    std::to_string(a) + " and " + std::to_string(b) +
                                    "; name the one of side " + std::to_string(i) +
                                    " in patch_curves");
        } else {
          c = it->second.front();
        }
      }
      NetworkCurveInfo& info = g.curves[c];
      const bool forward = info.ends[0] == a;
      if (info.patches[0] == p || info.patches[1] == p) {
        return invalid(field, "uses the curve joining " + std::to_string(a) + " and " +
                                  std::to_string(b) +
                                  " twice (a two-sided patch needs two curves: give both in "
                                  "curves and name them in patch_curves)");
      }
      if (info.patches[1] >= 0) {
        return invalid(field, "is the third patch on the curve joining " + std::to_string(a) +
                                  " and " + std::to_string(b) + " (patches[" +
                                  std::to_string(info.patches[0]) + "] and patches[" +
                                  std::to_string(info.patches[1]) +
                                  "]); a curve bounds at most two patches");
      }
      if (info.patches[0] >= 0) {
        const int other = info.patches[0];
        for (const auto& [oc, of] : g.sides[other]) {
          if (oc == c && of == forward) {
            return invalid(field, "walks the curve joining " + std::to_string(a) + " and " +
                                      std::to_string(b) + " in the same direction as patches[" +
                                      std::to_string(other) +
                                      "]; list every patch's corners in the same turning sense");
          }
        }
        info.patches[1] = p;
      } else {
        info.patches[0] = p;
      }
      g.sides[p].push_back({c, forward});
      (void)side;
    }
  }
  // Polylines and lengths.
  const int num_curves = static_cast<int>(g.curves.size());
  g.polylines.resize(num_curves);
  for (int c = 0; c < num_curves; ++c) {
    NetworkCurveInfo& info = g.curves[c];
    auto& line = g.polylines[c];
    line.push_back(request.vertices[info.ends[0]]);
    if (c < explicit_curves) {
      for (const Vec3& q : request.curves[c].points) line.push_back(q);
    }
    line.push_back(request.vertices[info.ends[1]]);
    double length = 0;
    for (std::size_t k = 0; k + 1 < line.size(); ++k) length += distance(line[k], line[k + 1]);
    if (!(length > 0) || !std::isfinite(length)) {
      const std::string field =
          c < explicit_curves ? indexed("curves", c) : indexed("patches", info.patches[0]);
      return invalid(field, "has a curve of zero length (joining " + std::to_string(info.ends[0]) +
                                " and " + std::to_string(info.ends[1]) + ")");
    }
    info.length = length;
    info.target = length / request.edge_length;
    if (!std::isfinite(info.target)) return invalid("edge_length", "is too small for this network");
  }
  // Fixed and previous counts.
  g.problem.targets.resize(num_curves);
  for (int c = 0; c < num_curves; ++c) g.problem.targets[c] = g.curves[c].target;
  g.problem.fixed.assign(num_curves, 0);
  g.problem.previous.assign(num_curves, 0);
  const auto resolve = [&](const std::vector<CurveCount>& list, const char* name,
                           std::vector<int>& out) -> std::optional<Error> {
    for (std::size_t i = 0; i < list.size(); ++i) {
      const CurveCount& cc = list[i];
      const std::string field = indexed(name, i);
      int c = cc.curve;
      if (c >= 0) {
        if (c >= num_curves) return invalid(field + ".curve", "is not a curve index");
      } else {
        auto it = by_ends.find(key_of(cc.ends[0], cc.ends[1]));
        if (it == by_ends.end() || cc.ends[0] == cc.ends[1]) {
          return invalid(field, "names no curve of the network (ends " +
                                    std::to_string(cc.ends[0]) + ", " + std::to_string(cc.ends[1]) +
                                    ")");
        }
        if (it->second.size() > 1) {
          return invalid(field, "names two curves with the same ends; give its curve index");
        }
        c = it->second.front();
      }
      if (cc.count < 1) return invalid(field + ".count", "must be at least 1");
      if (cc.count > request.context.limits.max_total) {
        return make_error(ErrorCode::kTooLarge,
                          field + ".count is above the limit of " +
                              std::to_string(request.context.limits.max_total) + " edges",
                          field + ".count");
      }
      out[c] = cc.count;
    }
    return std::nullopt;
  };
  if (auto err = resolve(request.fixed, "fixed", g.problem.fixed)) return *err;
  if (auto err = resolve(request.previous, "previous", g.problem.previous)) return *err;
  g.problem.patch_curves.resize(num_patches);
  for (int p = 0; p < num_patches; ++p) {
    for (const auto& [c, f] : g.sides[p]) g.problem.patch_curves[p].push_back(c);
  }
  g.problem.regularity = request.regularity;
  return g;
}

namespace {

// Where a curve meets its two patches, the welded valence of a vertex inside it is 4 plus the
// two patches' side defects there (side_defects); on a border curve 4 plus the one patch's.
// After every patch got its preferred layout, the patches whose defects add up beyond one
// at a curve vertex (a valence of 6 or 2 there), that have an interior vertex of valence
// above 5, or whose positions fold, take, one after another so that each sees its neighbours' final
// choice, the first of their ranked alternatives (ranked_layouts, topology only) that score better
// than their fill: curve vertices left at valence 6 or 2 first, interior vertices above valence 5,
// then the sum of |defect| on its sides; of those the best three are solved with positions in that
// order and the first that folds no more quads than the current fill is taken (a folding
// patch also takes an alternative of the same score that folds fewer). The rest keep their
// fill.
std::optional<Error> coordinate_sides(const NetworkRequest& request, const NetworkGraph& g,
                                      const std::vector<std::vector<Vec3>>& samples,
                                      std::vector<std::optional<PatchSolution>>& solved) {
  if (!request.fill) return std::nullopt;
  const int num_patches = static_cast<int>(g.sides.size());
  const int base = static_cast<int>(request.vertices.size());
  int slots = 0;
  for (const auto& c : g.curves) slots = std::max(slots, c.first_vertex + c.count - 1 - base);
  // sum[i]: the defects of the curve-interior vertex base + i over the patches counted in.
  std::vector<int> sum(slots, 0);
  const auto slot = [&](int p, std::size_t side, std::size_t k) {
    const auto [c, forward] = g.sides[p][side];
    const NetworkCurveInfo& info = g.curves[c];
    const int along = forward ? static_cast<int>(k) + 1 : info.count - 1 - static_cast<int>(k);
    return info.first_vertex + along - 1 - base;
  };
  const auto add = [&](int p, const std::vector<std::vector<int>>& d, int sign) {
    for (std::size_t i = 0; i < d.size(); ++i) {
      for (std::size_t k = 0; k < d[i].size(); ++k) sum[slot(p, i, k)] += sign * d[i][k];
    }
  };
  std::vector<std::vector<std::vector<int>>> defects(num_patches);
  for (int p = 0; p < num_patches; ++p) {
    defects[p] = side_defects(solved[p]->patch.mesh);
    add(p, defects[p], 1);
  }
  // Score of a fill (its side defects, its largest interior valence) for patch p with p's own
  // defects taken out of `sum`.
  const auto score = [&](int p, const std::vector<std::vector<int>>& d, int inner_valence) {
    long long bad = 0, off = 0;
    for (std::size_t i = 0; i < d.size(); ++i) {
      for (std::size_t k = 0; k < d[i].size(); ++k) {
        if (std::abs(sum[slot(p, i, k)] + d[i][k]) > 1) ++bad;
        off += std::abs(d[i][k]);
      }
    }
    const int inner = std::max(0, inner_valence - 5);
    return (bad * 64 + inner) * 4096 + off;
  };
  // The alternatives of a side vector, topology only (patches often share one).
  struct Candidate {
    Layout layout;
    std::vector<std::vector<int>> defects;
    int inner_valence = 0;
  };
  std::map<std::vector<int>, std::vector<Candidate>> alternatives;
  FillOptions topology;
  topology.context.limits = request.context.limits;
  topology.context.deadline = request.context.deadline;
  topology.positions = false;
  RankOptions ranking;
  ranking.context.limits = request.context.limits;
  ranking.context.deadline = request.context.deadline;
  ranking.measured = 0;
  const auto candidates_of = [&](const std::vector<int>& sides) -> const std::vector<Candidate>& {
    auto it = alternatives.find(sides);
    if (it != alternatives.end()) return it->second;
    std::vector<Candidate> list;
    if (auto ranked = ranked_layouts(sides, ranking)) {
      for (const RankedLayout& r : *ranked) {
        if (list.size() >= 48) break;
        auto q = fill_patch(sides, r.layout, topology);
        if (!q) continue;
        list.push_back({r.layout, side_defects(q->mesh), interior_max_valence(q->mesh)});
      }
    }
    return alternatives.emplace(sides, std::move(list)).first->second;
  };
  for (int p = 0; p < num_patches; ++p) {
    const QuadMesh& mesh = solved[p]->patch.mesh;
    const int folds = solved[p]->patch.quality ? solved[p]->patch.quality->inverted_quads : 0;
    bool needs = folds > 0 || interior_max_valence(mesh) > 5;
    for (std::size_t i = 0; i < defects[p].size() && !needs; ++i) {
      for (std::size_t k = 0; k < defects[p][i].size() && !needs; ++k) {
        needs = std::abs(sum[slot(p, i, k)]) > 1;
      }
    }
    if (!needs) continue;
    if (request.context.deadline.expired()) return deadline_error("the patches' sides");
    add(p, defects[p], -1);
    const Quadrangulation& now = solved[p]->patch;
    const std::vector<int>& sides = now.sides;
    const long long current = score(p, defects[p], interior_max_valence(mesh));
    std::vector<std::pair<long long, Layout>> better;  // (score, layout), better than current
    for (const Candidate& c : candidates_of(sides)) {
      if (c.layout == now.layout) continue;
      const long long v = score(p, c.defects, c.inner_valence);
      if (v < current || (folds > 0 && v == current)) better.push_back({v, c.layout});
    }
    std::stable_sort(better.begin(), better.end(),
                     [](const auto& a, const auto& b) { return a.first < b.first; });
    // The best few with positions: the first that folds no more than the current fill (fewer,
    // when it scores the same).
    for (std::size_t b = 0; b < better.size() && b < 4; ++b) {
      PatchRequest pr;
      pr.context = request.context;
      pr.context.boundary.kind = BoundarySpec::Kind::kPoints;
      pr.context.boundary.points.clear();
      pr.context.boundary.ring.clear();
      pr.context.threads = 1;
      pr.prefer = request.prefer;
      pr.positions = request.positions;
      pr.sides = sides;
      pr.layout = better[b].second;
      for (const auto& [c, forward] : g.sides[p]) {
        const auto& pts = samples[c];
        const int count = g.curves[c].count;
        for (int k = 0; k < count; ++k) {
          pr.context.boundary.points.push_back(forward ? pts[k] : pts[count - k]);
        }
      }
      auto again = solve(pr);
      if (!again) continue;
      const int now_folds = again->patch.quality ? again->patch.quality->inverted_quads : 0;
      if (now_folds > folds || (better[b].first == current && now_folds == folds)) continue;
      solved[p] = std::move(*again);
      defects[p] = side_defects(solved[p]->patch.mesh);
      break;
    }
    add(p, defects[p], 1);
  }
  return std::nullopt;
}

}  // namespace

Result<NetworkSolution> solve_network(const NetworkRequest& request) {
  if (request.context.deadline.expired()) return deadline_error("the queue");
  auto built = build_network(request);
  if (!built) return built.error();
  NetworkGraph& g = *built;
  CountOptions count_options = request.count_options;
  count_options.deadline = count_options.deadline.earliest(request.context.deadline);
  if (!count_options.irregularity) count_options.irregularity = fill_irregularity(request.prefer);
  auto counts = solve_counts(g.problem, count_options);
  if (!counts) return counts.error();
  NetworkSolution out;
  out.counts = std::move(*counts);
  const int num_curves = static_cast<int>(g.curves.size());
  const int num_patches = static_cast<int>(g.sides.size());
  for (int c = 0; c < num_curves; ++c) g.curves[c].count = out.counts.counts[c];

  // Sizes before any work: each patch's total, and the quads of all of them.
  double quads = 0;
  for (int p = 0; p < num_patches; ++p) {
    long long total = 0;
    for (const auto& [c, f] : g.sides[p]) total += g.curves[c].count;
    if (total > request.context.limits.max_total) {
      return make_error(ErrorCode::kTooLarge,
                        indexed("patches", p) + " gets " + std::to_string(total) +
                            " edges; the limit per patch is " +
                            std::to_string(request.context.limits.max_total) +
                            " (a larger edge_length lowers it)",
                        indexed("patches", p));
    }
    quads += expected_faces(static_cast<int>(g.sides[p].size()), total);
  }
  if (request.fill && quads > static_cast<double>(request.limits.max_quads)) {
    return make_error(ErrorCode::kTooLarge,
                      "the network would get about " + std::to_string(std::llround(quads)) +
                          " quads; the limit is " + std::to_string(request.limits.max_quads) +
                          " (a larger edge_length lowers it)",
                      "patches");
  }
  // Curve-interior vertex ids.
  int next_vertex = static_cast<int>(request.vertices.size());
  for (auto& c : g.curves) {
    c.first_vertex = next_vertex;
    next_vertex += c.count - 1;
  }
  out.curves = g.curves;
  if (!request.fill) return out;

  // Every curve sampled once; both its patches take the same points.
  std::vector<std::vector<Vec3>> samples(num_curves);
  for (int c = 0; c < num_curves; ++c) {
    sample(g.polylines[c], g.curves[c].length, g.curves[c].count, samples[c]);
  }
  std::vector<std::optional<PatchSolution>> solved(num_patches);
  std::vector<std::optional<Error>> errors(num_patches);
  std::atomic<bool> failed{false};
  const auto fill_one = [&](std::size_t index) {
    const int p = static_cast<int>(index);
    if (failed.load(std::memory_order_relaxed)) return;
    PatchRequest pr;
    pr.context = request.context;
    pr.context.boundary.kind = BoundarySpec::Kind::kPoints;
    pr.context.boundary.points.clear();
    pr.context.boundary.ring.clear();
    pr.context.threads = 1;
    pr.prefer = request.prefer;
    pr.positions = request.positions;
    for (const auto& [c, forward] : g.sides[p]) {
      const auto& pts = samples[c];
      pr.sides.push_back(g.curves[c].count);
      const int count = g.curves[c].count;
      for (int k = 0; k < count; ++k) {
        pr.context.boundary.points.push_back(forward ? pts[k] : pts[count - k]);
      }
    }
    auto s = solve(pr);
    if (!s) {
      errors[p] = s.error();
      failed.store(true, std::memory_order_relaxed);
      return;
    }
    solved[p] = std::move(*s);
  };
  if (request.parallel) {
    request.parallel(static_cast<std::size_t>(num_patches), fill_one);
  } else {
    for (int p = 0; p < num_patches; ++p) fill_one(p);
  }
  for (int p = 0; p < num_patches; ++p) {
    if (!errors[p]) continue;
    Error e = *errors[p];
    if (e.code == ErrorCode::kDeadlineExceeded) return e;
    e.field = indexed("patches", p) + (e.field.empty() ? "" : "." + e.field);
    e.message = indexed("patches", p) + ": " + e.message;
    return e;
  }
  if (failed.load()) return deadline_error("the patches");
  if (auto err = coordinate_sides(request, g, samples, solved)) return *err;

  // Weld: network vertices, curve interiors, then patch interiors.
  std::size_t faces_total = 0, interior_total = 0;
  for (int p = 0; p < num_patches; ++p) {
    const QuadMesh& m = solved[p]->patch.mesh;
    faces_total += m.faces.size();
    long long boundary = 0;
    for (const auto& [c, f] : g.sides[p]) boundary += g.curves[c].count;
    interior_total += m.vertices.size() - static_cast<std::size_t>(boundary);
  }
  QuadMesh& mesh = out.mesh;
  mesh.vertices.reserve(static_cast<std::size_t>(next_vertex) + interior_total);
  mesh.vertices = request.vertices;
  if (!request.positions) std::fill(mesh.vertices.begin(), mesh.vertices.end(), Vec3{0, 0, 0});
  for (int c = 0; c < num_curves; ++c) {
    for (int k = 1; k < g.curves[c].count; ++k) {
      mesh.vertices.push_back(request.positions ? samples[c][k] : Vec3{0, 0, 0});
    }
  }
  mesh.faces.reserve(faces_total);
  out.patches.resize(num_patches);
  std::vector<int> global;
  for (int p = 0; p < num_patches; ++p) {
    Quadrangulation& q = solved[p]->patch;
    const QuadMesh& m = q.mesh;
    global.assign(m.vertices.size(), -1);
    for (std::size_t i = 0; i < g.sides[p].size(); ++i) {
      const auto [c, forward] = g.sides[p][i];
      const NetworkCurveInfo& info = g.curves[c];
      const auto& ids = m.sides[i];
      const int count = info.count;
      for (int k = 0; k <= count; ++k) {
        const int along = forward ? k : count - k;  // position from ends[0]
        const int id = along == 0       ? info.ends[0]
                       : along == count ? info.ends[1]
                                        : info.first_vertex + along - 1;
        global[ids[k]] = id;
      }
    }
    for (std::size_t v = 0; v < m.vertices.size(); ++v) {
      if (global[v] >= 0) continue;
      global[v] = static_cast<int>(mesh.vertices.size());
      mesh.vertices.push_back(m.vertices[v]);
    }
    PatchFill& fill = out.patches[p];
    fill.first_face = static_cast<int>(mesh.faces.size());
    fill.face_count = static_cast<int>(m.faces.size());
    for (const Quad& f : m.faces)
      mesh.faces.push_back({global[f[0]], global[f[1]], global[f[2]], global[f[3]]});
    fill.sides = q.sides;
    fill.layout = std::move(q.layout);
    fill.parts = std::move(q.decomposition);
    fill.irregular_count = q.irregular_count;
    fill.quality = std::move(q.quality);
    solved[p].reset();
  }

  if (request.positions) {
    NetworkQuality nq;
    double sum = 0;
    long long quads_measured = 0;
    for (const PatchFill& f : out.patches) {
      if (!f.quality) continue;
      nq.min_scaled_jacobian = std::min(nq.min_scaled_jacobian, f.quality->min_scaled_jacobian);
      sum += f.quality->mean_scaled_jacobian * f.face_count;
      quads_measured += f.face_count;
      nq.poor_quads += f.quality->poor_quads;
      nq.inverted_quads += f.quality->inverted_quads;
    }
    nq.mean_scaled_jacobian = quads_measured > 0 ? sum / static_cast<double>(quads_measured) : 1.0;
    // Valences: faces around a vertex, plus two on a border curve (one more edge than faces
    // there, and the paper's +1 for a side), so that 4 is regular everywhere.
    std::vector<int> valence(mesh.vertices.size(), 0);
    for (const Quad& f : mesh.faces) {
      for (int k = 0; k < face_size(f); ++k) ++valence[f[k]];
    }
    for (const NetworkCurveInfo& c : g.curves) {
      if (c.patches[1] >= 0 || c.patches[0] < 0) continue;
      for (int k = 0; k < c.count - 1; ++k) valence[c.first_vertex + k] += 2;
    }
    for (std::size_t v = request.vertices.size(); v < valence.size(); ++v) {
      const int val = valence[v];
      if (static_cast<int>(nq.valences.size()) <= val) nq.valences.resize(val + 1, 0);
      ++nq.valences[val];
      if (val != 4) ++nq.irregular_vertices;
      nq.max_valence = std::max(nq.max_valence, val);
    }
    out.quality = std::move(nq);
  }
  return out;
}

}  // namespace qp
