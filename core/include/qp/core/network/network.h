#pragma once
// Patch networks: a layout of N-sided patches (2..16 sides) whose sides are curves shared by
// at most two patches becomes one conforming quad mesh. The stage above solve(): the curves
// get their edge counts from one exact program (counts.h), every curve is sampled by arc length
// once, every patch is filled by solve() on those points, and the mesh is welded by
// construction (one vertex id per network vertex and per curve-interior vertex).
//
// Numbering of the welded mesh:
//  - vertex i < vertices.size() is network vertex i (kept even when no patch uses it);
//  - then the interior vertices of every curve, curve by curve, from its ends[0] to ends[1];
//  - then each patch's own interior vertices, patch by patch;
//  - faces patch by patch (PatchFill::first_face), counter-clockwise as the patches' corners.

#include <array>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "qp/core/fill/fill_patch.h"
#include "qp/core/network/counts.h"
#include "qp/core/options.h"
#include "qp/core/quality/quality.h"
#include "qp/core/result.h"
#include "qp/core/topology/layout.h"
#include "qp/core/types.h"

namespace qp {

/// A curve given explicitly: its ends (network vertex ids) and, when it is not straight, the
/// points of its polyline between them (the ends themselves may be repeated or left out).
struct NetworkCurve {
  std::array<int, 2> ends{0, 0};
  std::vector<Vec3> points;
};

/// A count for one curve, named by its ends (or, with parallel curves, by `curve`, its index
/// in the answer's curve order).
struct CurveCount {
  std::array<int, 2> ends{0, 0};
  int curve = -1;  ///< >= 0: this curve, ends ignored
  int count = 0;
};

/// Caps on one network.
struct NetworkLimits {
  int max_patches = 20000;
  long long max_quads = 2'000'000;  ///< estimated from the counts before any patch is filled
};

/// Runs body(i) for every i in [0, n) on as many threads as the caller has (nullptr: in turn on
/// the calling thread). body is thread-safe across different i.
using ParallelFor =
    std::function<void(std::size_t n, const std::function<void(std::size_t)>& body)>;

/// The regularity weight a request gets when it names none: chosen on the benchmark cages
/// (docs/network.md, Regularity): about half the irregular vertices of tilings and a third
/// fewer on a UV sphere for a few tenths of an edge of deviation per curve.
constexpr double kDefaultRegularity = 0.5;

/// What one network request asks for.
struct NetworkRequest {
  std::vector<Vec3> vertices;
  /// Per patch: its corners (network vertex ids) in order; consecutive corners are joined by a
  /// curve, identified by its unordered ends.
  std::vector<std::vector<int>> patches;
  /// Per patch (optional; empty, or one list per patch): per side the index into `curves` of
  /// that side's curve, or -1 to find it by its ends. Needed only where two curves share both
  /// ends (the two sides of a two-sided patch).
  std::vector<std::vector<int>> patch_curves;
  std::vector<NetworkCurve> curves;
  double edge_length = 0;  ///< a curve's target count is its length / edge_length
  std::vector<CurveCount> fixed;
  std::vector<CurveCount> previous;
  /// Weight of the regularity term against one edge of deviation (0: the exact L1 optimum).
  double regularity = kDefaultRegularity;
  CountOptions count_options;
  /// Limits (per patch), geometry and deadline for every patch; boundary is set per patch.
  Context context;
  Prefer prefer = Prefer::kPaper;
  NetworkLimits limits;
  bool positions = true;  ///< false: topology only (every vertex at the origin)
  bool fill = true;       ///< false: the counts only
  ParallelFor parallel;   ///< how patches are filled (nullptr: one after another)
};

/// One curve of the network.
struct NetworkCurveInfo {
  std::array<int, 2> ends{0, 0};
  std::array<int, 2> patches{-1, -1};  ///< -1: none (a border curve has one patch)
  double length = 0;
  double target = 0;
  int count = 0;
  int first_vertex = 0;  ///< the mesh id of its first interior vertex (count - 1 of them)
};

/// One filled patch.
struct PatchFill {
  std::vector<int> sides;       ///< edge counts, in the patch's own side order
  Layout layout;                ///< sendable to /v1/quadrangulate with these sides
  std::vector<SubPatch> parts;  ///< a decomposition's parts (their sides name its variables)
  int irregular_count = 0;
  int first_face = 0;  ///< its faces are [first_face, first_face + face_count)
  int face_count = 0;
  std::optional<QualityReport> quality;
};

/// The whole mesh's quality: the patches' reports together, and the valences of the welded
/// mesh (network vertices keep the valence their network gives them and are counted apart).
struct NetworkQuality {
  double min_scaled_jacobian = 1.0;
  double mean_scaled_jacobian = 1.0;
  int poor_quads = 0;
  int inverted_quads = 0;
  /// Vertices other than network vertices whose valence (edges) is not 4 inside or on a curve
  /// between two patches, not 3 on a border curve.
  int irregular_vertices = 0;
  int max_valence = 4;  ///< over vertices other than network vertices (border ones + 1)
  /// valences[k]: vertices other than network vertices with k edges (border ones counted + 1).
  std::vector<int> valences;
};

struct NetworkSolution {
  std::vector<NetworkCurveInfo> curves;  ///< in curve order (explicit curves first)
  CountsResult counts;
  QuadMesh mesh;  ///< faces only (corners and sides empty)
  std::vector<PatchFill> patches;
  std::optional<NetworkQuality> quality;  ///< when positions were placed
};

/// The network's curves and counts program, before any count is chosen: what solve_network
/// checks first. Errors (fields name the item): kInvalidField ("vertices[i]" non-finite,
/// "patches[i]" with an index out of range, a repeated vertex, a curve in three or more
/// patches, sides walked the same way by two patches, "curves[i]" unused ends or non-finite
/// points, "fixed[i]"/"previous[i]" naming no curve, "edge_length"), kUnsupportedSides
/// ("patches[i]" outside 2..max_sides), kSideTooSmall ("patches[i]": a curve of zero length),
/// kTooLarge ("patches" above max_patches).
struct NetworkGraph {
  std::vector<NetworkCurveInfo> curves;
  std::vector<std::vector<Vec3>> polylines;  ///< per curve, from ends[0] to ends[1]
  /// Per patch, per side: its curve and whether the side walks it from ends[0] to ends[1].
  std::vector<std::vector<std::pair<int, bool>>> sides;
  CountProblem problem;
};
Result<NetworkGraph> build_network(const NetworkRequest& request);

/// The whole pipeline: build_network, solve_counts, then (request.fill) every patch through
/// solve() in parallel and the weld. Errors: those of build_network and solve_counts;
/// kTooLarge ("patches": more quads than limits.max_quads, or a patch total above the
/// per-patch limit); a patch's own error from solve() with its field prefixed "patches[i]";
/// kDeadlineExceeded.
Result<NetworkSolution> solve_network(const NetworkRequest& request);

}  // namespace qp
