#pragma once
// Request decoding: each route's JSON body is read once, field by field, into one parameter
// struct; the handlers then work on that struct only. The first bad field ends the decoding
// with a typed Error naming the field (unknown fields included), in the order the fields are
// listed in each parse_* function.

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "qp/api/handlers.h"
#include "qp/core/corners/corners.h"
#include "qp/core/explore/explore.h"
#include "qp/core/options.h"
#include "qp/core/result.h"
#include "qp/core/topology/layout.h"
#include "qp/core/types.h"

namespace qp::api::detail {

/// What every result route reads: /v1/quadrangulate bodies (and /v1/batch entries), and the
/// common part of /v1/adjust and /v1/transfer. Values are as written: solve() checks them.
struct ResultParams {
  std::vector<int> sides;  ///< as given (beyond int's range saturated); empty with a loop
  /// `boundary.loop` with the top-level `corners` and `num_sides` (instead of `sides`).
  std::optional<Loop> loop;
  OddMode odd = OddMode::kError;  ///< `odd`: "error" (default) or "triangle"
  /// An explicit layout: `pattern`, `layout`, or a decomposed result's `pattern` sent back
  /// (its layout).
  std::optional<NamedLayout> layout;
  /// The layout is a choice sent as `pattern`: the core's "layout..." error fields are named
  /// "pattern..." in the answer.
  bool layout_as_pattern = false;
  Prefer prefer = Prefer::kPaper;
  BoundarySpec boundary;
  /// `geometry`: "smooth" (default: fold-free, equal-edge default boundary) or "laplacian"
  /// (the paper's Eq. 1-2 positions on the regular N-gon).
  Geometry geometry = Geometry::kSmooth;
  bool alternatives = false;
  bool controls = false;
  std::optional<long long> deadline_ms;  ///< may only shorten the server's deadline
};

/// POST /v1/alternatives.
struct AlternativesParams {
  std::vector<int> sides;
  std::optional<long long> deadline_ms;
};

/// POST /v1/adjust: the result fields (a layout required) plus the variable and direction.
struct AdjustParams {
  ResultParams result;
  std::string variable;  ///< a pattern parameter's name or a decomposition layout's variable
  Direction direction = Direction::kIncrease;
};

/// POST /v1/transfer: the result fields (a layout required) plus both variables.
struct TransferParams {
  ResultParams result;
  std::string from, to;
};

/// POST /v1/batch: the entries stay JSON (each is decoded as a quadrangulate body when it
/// runs, so one bad entry fails alone).
struct BatchParams {
  /// An array of at most max_batch entries, inside the body given to parse_batch.
  const nlohmann::json* requests = nullptr;
  std::optional<long long> deadline_ms;
};

/// Parses a request body: 400 malformed_json for an empty body, invalid JSON or nesting deeper
/// than config.max_depth; 400 invalid_field when it is not an object.
Result<nlohmann::json> parse_body(std::string_view body, const ApiConfig& config);

/// The side counts of a body that is exactly `{"sides": [integers]}` (JSON whitespace allowed,
/// at least one integer of at most nine digits): what parse_body and parse_quadrangulate would
/// read from it, without a JSON tree. nullopt for any other body (decode that one as usual).
std::optional<std::vector<int>> plain_sides_body(std::string_view body, const ApiConfig& config);
/// Field decoders of each route: JSON types and shapes only. Errors: invalid_field (unknown,
/// missing or mistyped fields, an integer that does not fit). The values (sides, the layout,
/// variable names) are checked by the core when the request is solved.
Result<ResultParams> parse_quadrangulate(const nlohmann::json& body);
Result<AlternativesParams> parse_alternatives(const nlohmann::json& body);
Result<AdjustParams> parse_adjust(const nlohmann::json& body);
Result<TransferParams> parse_transfer(const nlohmann::json& body);
/// Also too_large (413) for more than config.max_batch entries.
Result<BatchParams> parse_batch(const nlohmann::json& body, const ApiConfig& config);

}  // namespace qp::api::detail
