#pragma once
// The pattern catalogue (paper Figures 4, 7, 8): data embedded at build time from
// core/data/catalogue.json, plus what the engine derives from it (constraint columns,
// constant vector, base edges and the polychord of every parameter).

#include <array>
#include <string>
#include <string_view>
#include <vector>

namespace qp {

/// One linear constraint `coeffs . v (relation) rhs` of a recipe.
struct LinearConstraint {
  enum class Relation { kLessEqual, kEqual, kGreaterEqual };
  std::vector<int> coeffs;
  Relation relation = Relation::kLessEqual;
  int rhs = 0;
};

/// The ILP recipe that picks a pattern's default parameters (catalogue README section 6.2).
struct Recipe {
  int centering_index = -1;  ///< parameter to centre, or -1
  int centering_half_width = 1;
  std::vector<LinearConstraint> extra_constraints;
  std::vector<int> objective;  ///< one coefficient per parameter
  bool maximize = true;
};

/// A catalogue entry exactly as the data gives it (the build embeds these).
struct PatternData {
  std::string key;
  int num_sides = 0;
  int id = 0;
  int default_order = -1;                 ///< position in the default order, -1 when never tried
  std::vector<std::string> labels;        ///< C0..C{N-1}, then V0..
  std::vector<std::array<int, 4>> faces;  ///< CCW, as label indices
  std::vector<std::string> parameters;
  std::vector<std::array<int, 2>> seeds;  ///< per parameter: seed edge [from, to], {-1,-1} for p_i
  Recipe recipe;
  int irregular_count = 0;
};

/// The embedded data (generated from core/data/catalogue.json).
const std::vector<PatternData>& catalogue_data();

/// A pattern ready for the engine: the data plus everything derived from faces and seeds.
struct Pattern {
  PatternData data;
  int num_sides = 0;
  int num_params = 0;
  /// Per parameter: the padded side for p_i, else -1.
  std::vector<int> padding_side;
  /// Per parameter, N entries: edges one unit adds to each side (derived).
  std::vector<std::vector<int>> columns;
  /// Side counts with all parameters 0 (derived).
  std::vector<int> constant;
  /// Base edges as label pairs (lower label index first).
  std::vector<std::array<int, 2>> edges;
  /// Per base edge: the parameter whose polychord contains it, or -1.
  std::vector<int> edge_param;
  /// Per face: edge ids of its sides (f0f1, f1f2, f2f3, f3f0).
  std::vector<std::array<int, 4>> face_edges;
  /// Per side: base labels from C_i to C_{i+1} inclusive.
  std::vector<std::vector<int>> side_labels;
  /// Per parameter: the sides where its strip ends (for p_i: i-1 and i+1).
  std::vector<std::array<int, 2>> end_sides;

  int id() const { return data.id; }
  const std::string& key() const { return data.key; }
  int irregular_count() const { return data.irregular_count; }
  /// Index of a parameter by name, or -1.
  int parameter_index(std::string_view name) const;
};

/// All patterns, derived once (thread-safe static initialisation).
const std::vector<Pattern>& patterns();
/// The patterns with N sides, by id (empty for unsupported N); listed once per N.
const std::vector<const Pattern*>& patterns_for(int num_sides);
/// The pattern N_id, or nullptr.
const Pattern* find_pattern(int num_sides, int id);
/// Pattern ids tried by the default selection for N, in order.
std::vector<int> default_selection_order(int num_sides);

/// The side index of the input that pattern side i plays under permutation r (pi_r(i)).
int permuted_side(int i, int permutation, int num_sides);
/// l'_i = l_{pi_r(i)}: the input as the pattern sees it.
std::vector<int> permute_sides(const std::vector<int>& sides, int permutation);

/// Derives a Pattern from its data. Throws std::logic_error when the data is inconsistent
/// (non-quad, non-manifold, a polychord that crosses itself or another parameter's).
Pattern derive_pattern(const PatternData& data);

}  // namespace qp
