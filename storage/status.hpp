// Status and Result<T>: how every layer reports expected failures.
//
// Owns: the error vocabulary of asbuilt. A Status is a code plus a message that names the file,
// position and problem; Result<T> is a value or a Status. Both are [[nodiscard]] so a failure
// cannot be dropped silently (in the spirit of RocksDB's Status). Exceptions are thrown only at
// the CLI/API edge; asserts are for programmer errors only.
// Thread-safety: value types; distinct objects may be used from any thread.
#pragma once

#include <cassert>
#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <variant>

namespace asbuilt {

enum class StatusCode : std::uint8_t {
  kOk = 0,
  kInvalidArgument,  // the caller asked for something meaningless (usage error)
  kBadInput,         // an input file or message is malformed
  kNotFound,         // a scan, layer, tile or file does not exist
  kCorruption,       // stored data fails its checksum or structure checks
  kIoError,          // the operating system refused (disk full, permissions, ...)
  kUnsupported,      // valid but not handled (e.g. a newer archive format)
  kCancelled,        // stopped on request (SIGINT); finished work is committed
  kInternal,         // a bug: an invariant did not hold
};

std::string_view StatusCodeName(StatusCode code);

class [[nodiscard]] Status {
 public:
  Status() = default;
  Status(StatusCode code, std::string message) : code_(code), message_(std::move(message)) {}

  static Status Ok() { return {}; }
  static Status InvalidArgument(std::string m) {
    return {StatusCode::kInvalidArgument, std::move(m)};
  }
  static Status BadInput(std::string m) { return {StatusCode::kBadInput, std::move(m)}; }
  static Status NotFound(std::string m) { return {StatusCode::kNotFound, std::move(m)}; }
  static Status Corruption(std::string m) { return {StatusCode::kCorruption, std::move(m)}; }
  static Status IoError(std::string m) { return {StatusCode::kIoError, std::move(m)}; }
  static Status Unsupported(std::string m) { return {StatusCode::kUnsupported, std::move(m)}; }
  static Status Cancelled(std::string m) { return {StatusCode::kCancelled, std::move(m)}; }
  static Status Internal(std::string m) { return {StatusCode::kInternal, std::move(m)}; }

  bool ok() const { return code_ == StatusCode::kOk; }
  StatusCode code() const { return code_; }
  const std::string& message() const { return message_; }

  // "corruption: tile 0/points/3/7: checksum mismatch".
  std::string ToString() const;

  // Prefixes the message with where the failure happened ("scan.ptx: line 12: ...").
  // An ok status stays ok.
  Status WithContext(std::string_view where) const;

 private:
  StatusCode code_ = StatusCode::kOk;
  std::string message_;
};

// A value or the Status saying why there is none.
template <typename T>
class [[nodiscard]] Result {
 public:
  Result(T value) : state_(std::move(value)) {}        // NOLINT: implicit by design
  Result(Status status) : state_(std::move(status)) {  // NOLINT: implicit by design
    assert(!std::get<Status>(state_).ok() && "Result built from an ok Status has no value");
  }

  bool ok() const { return std::holds_alternative<T>(state_); }
  const Status& status() const {
    static const Status kOkStatus;
    return ok() ? kOkStatus : std::get<Status>(state_);
  }
  // REQUIRES: ok().
  T& value() & {
    assert(ok());
    return std::get<T>(state_);
  }
  const T& value() const& {
    assert(ok());
    return std::get<T>(state_);
  }
  // By value, so `for (auto& x : F().value())` does not dangle: a T&& into the temporary Result
  // would die at the end of the range-for's initialiser.
  T value() && {
    assert(ok());
    return std::get<T>(std::move(state_));
  }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }

 private:
  std::variant<T, Status> state_;
};

}  // namespace asbuilt

#define ASBUILT_CONCAT_INNER(a, b) a##b
#define ASBUILT_CONCAT(a, b) ASBUILT_CONCAT_INNER(a, b)

// Returns the Status of `expr` from the enclosing function when it is not ok.
#define ASBUILT_RETURN_IF_ERROR(expr) \
  ASBUILT_RETURN_IF_ERROR_IMPL(ASBUILT_CONCAT(asbuilt_status_, __COUNTER__), expr)
#define ASBUILT_RETURN_IF_ERROR_IMPL(tmp, expr) \
  do {                                          \
    ::asbuilt::Status tmp = (expr);             \
    if (!tmp.ok()) return tmp;                  \
  } while (false)

// `lhs = value of expr`, or returns its Status from the enclosing function.
#define ASBUILT_ASSIGN_OR_RETURN(lhs, expr) \
  ASBUILT_ASSIGN_OR_RETURN_IMPL(ASBUILT_CONCAT(asbuilt_result_, __COUNTER__), lhs, expr)
#define ASBUILT_ASSIGN_OR_RETURN_IMPL(tmp, lhs, expr) \
  auto tmp = (expr);                                  \
  if (!tmp.ok()) return tmp.status();                 \
  lhs = std::move(tmp).value()
