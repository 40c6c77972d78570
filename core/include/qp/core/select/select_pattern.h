#pragma once
// Selection stage: which (pattern, permutation, parameters) fills the input. Each pattern's
// default recipe runs as integer programs (paper section 2.3, catalogue README section 6).

#include <optional>
#include <vector>

#include "qp/core/catalogue/catalogue.h"
#include "qp/core/result.h"
#include "qp/core/select/selection_cache.h"
#include "qp/core/types.h"

namespace qp {

/// How a recipe treats its extra constraints.
enum class RecipeMode {
  kStrict,               ///< centring, extra constraints, objective: the default selection
  kFallbackToEqualities  ///< as kStrict; if that fails but A.v = b alone is feasible, optimise
                         ///< the same objective under A.v = b only (used to list alternatives)
};

/// Runs the pattern's default recipe for the input as the pattern sees it (`permuted` =
/// l o pi). Returns the parameter vector, or nullopt when the pattern does not fit.
std::optional<std::vector<long long>> run_recipe(const Pattern& pattern,
                                                 const std::vector<int>& permuted,
                                                 RecipeMode mode = RecipeMode::kStrict);

/// A recipe's parameters, and whether the fallback to the equalities alone produced them.
struct RecipeOutcome {
  std::vector<long long> values;
  bool relaxed = false;
};

/// As run_recipe, in one pass: with kFallbackToEqualities, `relaxed` tells whether the strict
/// recipe failed and the equalities-only fallback gave the values.
std::optional<RecipeOutcome> run_recipe_outcome(const Pattern& pattern,
                                                const std::vector<int>& permuted,
                                                RecipeMode mode = RecipeMode::kStrict);

/// The exact pre-check run before any solver: true only when A.v = b (b = l' - constant) has
/// no integer solution v >= 0, shown by a negative entry of b, a Farkas vector y (y^T A >= 0,
/// y^T b < 0) or a congruence (y^T A = 0 mod d, y^T b != 0 mod d) from a small fixed set.
/// False means "not ruled out" (GLPK decides). \pre b.size() == pattern.num_sides.
bool equalities_surely_infeasible(const Pattern& pattern, const std::vector<long long>& b);

/// Checks the input against the limits. Errors: kUnsupportedSides, kSideTooSmall,
/// kOddTotal, kTooFewEdges, kTooLarge (field "sides").
std::optional<Error> validate_sides(const std::vector<int>& sides, const Limits& limits);

/// The paper's default choice: patterns in the default order, permutations 0..2N-1, first
/// success wins. With a `cache`, the sides are looked up first and computed choices stored
/// (the answer is the same either way). \pre sides valid (validate_sides). Errors: kNoPattern
/// (never for valid N <= 6).
Result<PatternChoice> select_default(const std::vector<int>& sides,
                                     SelectionCache* cache = nullptr);

/// True when the pattern's equations A.v + constant = l' hold exactly (l' = permuted input).
bool satisfies_equations(const Pattern& pattern, const std::vector<int>& permuted,
                         const std::vector<long long>& values);

/// Checks an explicit choice for the input. Errors: kInvalidField (unknown pattern id for N,
/// permutation out of 0..2N-1, wrong number of values; field "pattern.id" etc.),
/// kInfeasibleChoice (negative values, or the pattern's equations fail for these sides).
std::optional<Error> check_choice(const std::vector<int>& sides, const PatternChoice& choice);

}  // namespace qp
