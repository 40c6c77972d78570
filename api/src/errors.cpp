#include "qp/api/errors.h"

#include <nlohmann/json.hpp>
#include <stdexcept>

namespace qp::api {
namespace {

constexpr ErrorInfo kTable[] = {
    {ErrorCode::kOddTotal, "odd_total", 422},
    {ErrorCode::kUnsupportedSides, "unsupported_sides", 422},
    {ErrorCode::kSideTooSmall, "side_too_small", 422},
    {ErrorCode::kTooFewEdges, "too_few_edges", 422},
    {ErrorCode::kTooLarge, "too_large", 413},
    {ErrorCode::kInvalidField, "invalid_field", 400},
    {ErrorCode::kInfeasibleChoice, "infeasible_choice", 422},
    {ErrorCode::kUnknownVariable, "unknown_variable", 422},
    {ErrorCode::kAdjustmentInfeasible, "adjustment_infeasible", 422},
    {ErrorCode::kTransferInfeasible, "transfer_infeasible", 422},
    {ErrorCode::kNoPattern, "no_pattern", 422},
    {ErrorCode::kDeadlineExceeded, "deadline_exceeded", 503},
    {ErrorCode::kCountsInfeasible, "counts_infeasible", 422},
    {ErrorCode::kMalformedJson, "malformed_json", 400},
    {ErrorCode::kPayloadTooLarge, "payload_too_large", 413},
    {ErrorCode::kUnsupportedMediaType, "unsupported_media_type", 415},
    {ErrorCode::kNotFound, "not_found", 404},
    {ErrorCode::kMethodNotAllowed, "method_not_allowed", 405},
    {ErrorCode::kInternal, "internal", 500},
};

}  // namespace

const ErrorInfo& error_info(ErrorCode code) {
  for (const auto& row : kTable) {
    if (row.code == code) return row;
  }
  throw std::logic_error("error code missing from the table");
}

std::string_view error_name(ErrorCode code) { return error_info(code).wire; }

std::optional<ErrorCode> error_from_name(std::string_view wire) {
  for (const auto& row : kTable) {
    if (row.wire == wire) return row.code;
  }
  return std::nullopt;
}

const ErrorInfo* error_table_begin() { return std::begin(kTable); }
const ErrorInfo* error_table_end() { return std::end(kTable); }

std::string error_body(const Error& error) {
  nlohmann::json e = {{"code", std::string(error_name(error.code))}, {"message", error.message}};
  if (!error.field.empty()) e["field"] = error.field;
  // Messages may quote user input (a path, a field name): never throw on invalid UTF-8.
  return nlohmann::json{{"error", e}}.dump(-1, ' ', false,
                                           nlohmann::json::error_handler_t::replace);
}

}  // namespace qp::api
