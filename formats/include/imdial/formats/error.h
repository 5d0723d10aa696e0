// The single error type of imdial, the Result wrapper the libraries return, and the exit codes
// the CLI maps them to. Libraries return errors as values; only tools/ turns them into exits.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

namespace imdial {

// Process exit codes, used by every subcommand.
enum class ExitCode : int {
  kOk = 0,        // the command ran and found nothing wrong
  kFindings = 1,  // the command ran and found problems (validation findings, skipped records)
  kInput = 2,     // usage error, or an input that cannot be read
  // A broken invariant only: an internal error (a bug in imdial: "imdial: internal error: ...")
  // or a broken installation (the image codecs module missing). Never bad input.
  kInvariant = 3,
};

// Where and what went wrong. Rendered as one line:
//   FILE:LINE: FIELD: MESSAGE          (line-oriented inputs such as JSON Lines)
//   FILE:@OFFSET: FIELD: MESSAGE       (byte offsets, for whole-file JSON)
// Parts that are unknown are left out.
struct Error {
  std::string file;
  std::int64_t line = 0;     // 1-based; 0 = not applicable
  std::int64_t offset = -1;  // byte offset; -1 = not applicable
  std::string field;         // field path, e.g. "rounds[0].ask" or "task 17: annotation 40"
  std::string message;

  std::string str() const;
};

inline Error make_error(std::string message, std::string field = {}) {
  Error e;
  e.field = std::move(field);
  e.message = std::move(message);
  return e;
}

// An error placed in a file: as a whole, at a 1-based line, or at a byte offset. The one way
// readers locate what they found, so every located error renders the same.
inline Error file_error(std::string_view file, std::string message, std::string field = {}) {
  Error e = make_error(std::move(message), std::move(field));
  e.file = std::string(file);
  return e;
}
inline Error at_line(Error e, std::string_view file, std::int64_t line) {
  e.file = std::string(file);
  e.line = line;
  e.offset = -1;
  return e;
}
inline Error at_offset(Error e, std::string_view file, std::int64_t offset) {
  e.file = std::string(file);
  e.line = 0;
  e.offset = offset;
  return e;
}

// Either a value or an Error. Small by design: ok(), value(), error(), and moving the value out.
template <class T>
class [[nodiscard]] Result {
 public:
  Result(T value) : v_(std::move(value)) {}         // NOLINT: implicit by design
  Result(Error error) : v_(std::move(error)) {}     // NOLINT
  bool ok() const { return v_.index() == 0; }
  explicit operator bool() const { return ok(); }
  T& value() & { return std::get<0>(v_); }
  const T& value() const& { return std::get<0>(v_); }
  T&& value() && { return std::get<0>(std::move(v_)); }
  T* operator->() { return &std::get<0>(v_); }
  const T* operator->() const { return &std::get<0>(v_); }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }
  T&& operator*() && { return std::move(*this).value(); }
  const Error& error() const { return std::get<1>(v_); }
  Error& error() { return std::get<1>(v_); }

 private:
  std::variant<T, Error> v_;
};

// Success or an Error, for operations without a value.
class [[nodiscard]] Status {
 public:
  Status() = default;
  Status(Error error) : e_(std::move(error)) {}  // NOLINT
  static Status Ok() { return {}; }
  bool ok() const { return !e_.has_value(); }
  explicit operator bool() const { return ok(); }
  const Error& error() const { return *e_; }
  Error& error() { return *e_; }

 private:
  std::optional<Error> e_;
};

// Thrown only by code that cannot return a value (constructors, callbacks); the CLI boundary
// catches it once. Libraries prefer Result/Status.
struct InputError {
  Error error;
};

}  // namespace imdial
