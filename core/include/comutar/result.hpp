// Error values for comutar: expected failures are a Status or a Result<T>, never an exception
// across a module boundary. Misuse (a bug in the caller) may still throw std::logic_error.
#pragma once

#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <variant>

namespace comutar {

enum class ErrorCode {
  kInvalidArgument,    // bad input: malformed manifest, out-of-range parameter, bad value
  kNotFound,           // missing file, unknown name
  kAlreadyExists,      // duplicate name
  kAbiMismatch,        // plugin built against another SDK
  kPluginError,        // plugin misbehaved: no entry point, threw, broke its contract
  kResourceExceeded,   // admission refused: a share-restricted resource would overflow
  kFailedPrecondition, // operation not valid in the current state
  kInternal,
};

const char* to_string(ErrorCode code) noexcept;

class Error {
 public:
  Error(ErrorCode code, std::string message) : code_(code), message_(std::move(message)) {}
  ErrorCode code() const noexcept { return code_; }
  const std::string& message() const noexcept { return message_; }
  // "not_found: no plugin 'x' in ..."
  std::string to_string() const;

 private:
  ErrorCode code_;
  std::string message_;
};

class [[nodiscard]] Status {
 public:
  Status() = default;
  Status(Error error) : error_(std::move(error)) {}  // NOLINT: implicit by design
  static Status ok_status() { return {}; }
  bool ok() const noexcept { return !error_.has_value(); }
  explicit operator bool() const noexcept { return ok(); }
  const Error& error() const {
    if (!error_) throw std::logic_error("Status::error() on an ok status");
    return *error_;
  }
  std::string message() const { return error_ ? error_->message() : std::string("ok"); }

 private:
  std::optional<Error> error_;
};

template <class T>
class [[nodiscard]] Result {
 public:
  Result(T value) : v_(std::move(value)) {}        // NOLINT: implicit by design
  Result(Error error) : v_(std::move(error)) {}    // NOLINT: implicit by design
  bool ok() const noexcept { return std::holds_alternative<T>(v_); }
  explicit operator bool() const noexcept { return ok(); }
  const T& value() const& { check(); return std::get<T>(v_); }
  T& value() & { check(); return std::get<T>(v_); }
  T&& value() && { check(); return std::get<T>(std::move(v_)); }
  const T& operator*() const& { return value(); }
  T& operator*() & { return value(); }
  const T* operator->() const { return &value(); }
  T* operator->() { return &value(); }
  const Error& error() const {
    if (ok()) throw std::logic_error("Result::error() on a value");
    return std::get<Error>(v_);
  }
  Status status() const { return ok() ? Status() : Status(error()); }

 private:
  void check() const {
    if (!ok()) throw std::logic_error("Result::value() on an error: " + std::get<Error>(v_).message());
  }
  std::variant<T, Error> v_;
};

}  // namespace comutar

#define COMUTAR_RETURN_IF_ERROR(expr)                  \
  do {                                                 \
    ::comutar::Status comutar_status_ = (expr);        \
    if (!comutar_status_.ok()) return comutar_status_.error(); \
  } while (false)

// COMUTAR_ASSIGN_OR_RETURN(lhs, expr): evaluates `expr` (a Result<T>); on an error returns it
// from the enclosing function (which returns a Status or a Result<U>), else moves the value into
// `lhs`, which may declare a variable:  COMUTAR_ASSIGN_OR_RETURN(auto plane, DataPlane::create(o));
// It expands to several statements: under an `if`, put it in braces.
#define COMUTAR_CONCAT_INNER_(a, b) a##b
#define COMUTAR_CONCAT_(a, b) COMUTAR_CONCAT_INNER_(a, b)
#define COMUTAR_ASSIGN_OR_RETURN(lhs, expr) \
  COMUTAR_ASSIGN_OR_RETURN_IMPL_(COMUTAR_CONCAT_(comutar_result_, __LINE__), lhs, expr)
#define COMUTAR_ASSIGN_OR_RETURN_IMPL_(tmp, lhs, expr) \
  auto tmp = (expr);                                  \
  if (!tmp.ok()) return tmp.error();                  \
  lhs = std::move(tmp).value()
