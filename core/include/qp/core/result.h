#pragma once
// Typed, input-dependent failures of the core. Bugs are exceptions; bad inputs are values.

#include <string>
#include <utility>
#include <variant>

namespace qp {

/// Every input-dependent failure the core (and the layers above it) can report.
/// The wire names and HTTP statuses live in one table in qp/api/errors.h.
enum class ErrorCode {
  kOddTotal,              ///< sum of the sides is odd
  kUnsupportedSides,      ///< number of sides outside the supported range
  kSideTooSmall,          ///< a side below one edge
  kTooFewEdges,           ///< total below 4, e.g. (1, 1)
  kTooLarge,              ///< total above the configured cap
  kInvalidField,          ///< a field has the wrong type, shape or value
  kInfeasibleChoice,      ///< explicit pattern choice does not satisfy the pattern's equations
  kUnknownVariable,       ///< a variable name the pattern does not have
  kAdjustmentInfeasible,  ///< no parameter vector satisfies the requested adjustment
  kTransferInfeasible,    ///< a transfer between two variables is not possible
  kNoPattern,             ///< no catalogue pattern fits (cannot happen for valid input; kept typed)
  kDeadlineExceeded,      ///< the request's deadline passed before the work finished
  kCountsInfeasible,      ///< a network's fixed counts leave a patch without a valid total
  // Failures of the layers above the core (request decoding and transport).
  kMalformedJson,         ///< the body is not JSON
  kPayloadTooLarge,       ///< the body is over the byte limit
  kUnsupportedMediaType,  ///< the body is not declared as JSON
  kNotFound,              ///< no such route
  kMethodNotAllowed,      ///< the route exists, not with this method
  kInternal,              ///< last resort; no tested input reaches it
};

/// A failure: its code, a human-readable message and, where one is to blame, the field.
struct Error {
  ErrorCode code;
  std::string message;
  std::string field;
};

/// Either a value or an Error.
template <class T>
class Result {
 public:
  Result(T value) : v_(std::move(value)) {}      // NOLINT(google-explicit-constructor)
  Result(Error error) : v_(std::move(error)) {}  // NOLINT(google-explicit-constructor)

  bool ok() const { return v_.index() == 0; }
  explicit operator bool() const { return ok(); }
  const T& value() const& { return std::get<0>(v_); }
  T& value() & { return std::get<0>(v_); }
  T&& value() && { return std::get<0>(std::move(v_)); }
  const T& operator*() const& { return value(); }
  T& operator*() & { return value(); }
  const T* operator->() const { return &value(); }
  T* operator->() { return &value(); }
  const Error& error() const { return std::get<1>(v_); }

 private:
  std::variant<T, Error> v_;
};

inline Error make_error(ErrorCode code, std::string message, std::string field = {}) {
  return Error{code, std::move(message), std::move(field)};
}

}  // namespace qp
