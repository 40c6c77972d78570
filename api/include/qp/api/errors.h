#pragma once
// The one table that maps error codes to their wire names and HTTP statuses.
// docs/errors.md lists the same table for clients.

#include <optional>
#include <string>
#include <string_view>

#include "qp/core/result.h"

namespace qp::api {

struct ErrorInfo {
  ErrorCode code;
  std::string_view wire;  ///< stable string sent in error.code
  int http_status;
};

/// The table row of a code.
const ErrorInfo& error_info(ErrorCode code);
/// The wire name of a code, e.g. "odd_total".
std::string_view error_name(ErrorCode code);
/// Looks a wire name up; nullopt when unknown.
std::optional<ErrorCode> error_from_name(std::string_view wire);
/// All rows, in declaration order.
const ErrorInfo* error_table_begin();
const ErrorInfo* error_table_end();

/// `{"error": {"code", "message", "field"?}}` as text.
std::string error_body(const Error& error);

}  // namespace qp::api
