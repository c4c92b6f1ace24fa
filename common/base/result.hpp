#pragma once
// Errors as values: Status (a code and a message) and Result<T> (a value or a Status).
// Used at every component boundary; exceptions stay inside a component.

#include <cassert>
#include <optional>
#include <string>
#include <utility>
#include <variant>

namespace ldst {

enum class StatusCode {
  kOk = 0,
  kInvalidArgument,     ///< the caller's input is malformed; the message names the field
  kNotFound,            ///< a named resource does not exist
  kFailedPrecondition,  ///< the input is well formed but cannot be used (e.g. unobservable)
  kUnavailable,         ///< a peer or device is not there (yet)
  kAborted,             ///< conflicting work in progress
  kIoError,             ///< a file or socket failed
  kInternal,            ///< a bug: an invariant did not hold
  kUnauthenticated,     ///< no valid credentials were given (gRPC UNAUTHENTICATED, HTTP 401)
  kPermissionDenied,    ///< the caller is known but may not do this (PERMISSION_DENIED, 403)
};

const char* StatusCodeName(StatusCode code);

class Status {
 public:
  Status() = default;
  Status(StatusCode code, std::string message) : code_(code), message_(std::move(message)) {}
  static Status Ok() { return {}; }

  bool ok() const { return code_ == StatusCode::kOk; }
  StatusCode code() const { return code_; }
  const std::string& message() const { return message_; }
  /// "INVALID_ARGUMENT: range_m must be > 0" style text for logs.
  std::string ToString() const;

 private:
  StatusCode code_ = StatusCode::kOk;
  std::string message_;
};

inline Status InvalidArgument(std::string message) {
  return {StatusCode::kInvalidArgument, std::move(message)};
}
inline Status NotFound(std::string message) { return {StatusCode::kNotFound, std::move(message)}; }
inline Status FailedPrecondition(std::string message) {
  return {StatusCode::kFailedPrecondition, std::move(message)};
}
inline Status IoError(std::string message) { return {StatusCode::kIoError, std::move(message)}; }

/// A value or the Status that explains why there is none.
template <typename T>
class Result {
 public:
  Result(T value) : storage_(std::move(value)) {}        // NOLINT(google-explicit-constructor)
  Result(Status status) : storage_(std::move(status)) {  // NOLINT(google-explicit-constructor)
    assert(!std::get<Status>(storage_).ok() && "a Result built from a Status must carry an error");
  }

  bool ok() const { return std::holds_alternative<T>(storage_); }
  explicit operator bool() const { return ok(); }

  const T& value() const& { return std::get<T>(storage_); }
  T& value() & { return std::get<T>(storage_); }
  T&& value() && { return std::get<T>(std::move(storage_)); }
  const T& operator*() const& { return value(); }
  T& operator*() & { return value(); }
  const T* operator->() const { return &value(); }
  T* operator->() { return &value(); }

  /// The error; Status::Ok() when there is a value.
  Status status() const { return ok() ? Status::Ok() : std::get<Status>(storage_); }

 private:
  std::variant<T, Status> storage_;
};

}  // namespace ldst
