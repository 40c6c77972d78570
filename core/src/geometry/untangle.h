// Internal to qp_core: fold-free, shape-improving interior positions of a planar quad layout
// with its boundary fixed, after Garanzha, Kaporin, Kushner, Ray, Levy, "Foldover-free maps in 50
// lines of code" (2021). Each quad corner is a triangle; its Jacobian against a square corner of
// the mean quad size enters an elliptic energy (shape plus a little area), which is first minimised
// with a regularised denominator that lets folded corners exist (untangling), then with the
// exact barrier (smoothing), by projected Newton steps from the Laplacian start.
#pragma once

#include <vector>

#include "qp/core/deadline.h"
#include "qp/core/types.h"

namespace qp::detail {

/// A fold, or a corner the positions control with scaled Jacobian below this, triggers the
/// optimisation (quads between it and kSmoothSeed are left as the Laplacian placed them unless
/// they are near such a corner: cost).
inline constexpr double kSmoothTrigger = 0.2;
/// Once triggered, every quad with such a corner below this seeds the region that moves.
inline constexpr double kSmoothSeed = 0.3;

struct SmoothOutcome {
  bool changed = false;          ///< interior positions were moved
  bool deadline_passed = false;  ///< stopped early (positions then as on entry)
  int newton_steps = 0;          ///< Newton iterations over all rounds
};

/// Improves the interior of a planar quad layout in place: `pos` holds x, y (z is neither read
/// nor written), faces are counter-clockwise, vertices with fixed[v] != 0 stay. Does nothing
/// unless a quad is folded or has a corner with scaled Jacobian below kSmoothTrigger that is not
/// set by the boundary alone (a corner whose three vertices are all fixed). Only the region
/// around such quads (and those below kSmoothSeed) moves, grown until it suffices; the result
/// is kept only if it has fewer folds, or as many and a worst corner at least as good.
/// Deterministic, single-threaded.
SmoothOutcome smooth_layout(const std::vector<Quad>& faces, const std::vector<char>& fixed,
                            std::vector<Vec3>& pos, const Deadline& deadline);

/// Faces of a surface over the plane z = 0 (faces counter-clockwise seen from +z) with a corner
/// that is not set by the boundary alone and is not positive against the quad's own Newell
/// normal (oriented to +z), as measure_quality counts folds; ascending.
std::vector<int> surface_folds(const std::vector<Quad>& faces, const std::vector<char>& fixed,
                               const std::vector<Vec3>& pos);

}  // namespace qp::detail
