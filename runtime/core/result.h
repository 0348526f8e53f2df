// The one error model of stfx: every module boundary returns Result<T>.
// std::expected is C++23 and Debian 12 packages no tl::expected, so this is a
// deliberately small stand-in with the same shape (has_value, value, error).
#pragma once

#include <string>
#include <utility>
#include <variant>

namespace stfx {

// BadInput: the user's file, config or argument is wrong (CLI exit 2).
// Internal: something on our side failed: a bug, memory, a device (CLI exit 1).
// Io: the system refused to write or read an output (no permission, a full
// disk, a read-only filesystem, an I/O error) (CLI exit 3).
// Interrupted: SIGINT/SIGTERM stopped the work; outputs were removed (CLI
// exit 128 + the signal, as shells report it).
enum class ErrorKind { BadInput, Internal, Io, Interrupted };

struct Error {
  ErrorKind kind = ErrorKind::Internal;
  // One line, already naming the place: "file:line: problem" or "file: problem".
  std::string message;
};

inline Error bad_input(std::string message) {
  return Error{ErrorKind::BadInput, std::move(message)};
}
inline Error internal_error(std::string message) {
  return Error{ErrorKind::Internal, std::move(message)};
}
inline Error io_error(std::string message) {
  return Error{ErrorKind::Io, std::move(message)};
}
inline Error interrupted_error(std::string message) {
  return Error{ErrorKind::Interrupted, std::move(message)};
}

template <class T>
class [[nodiscard]] Result {
 public:
  Result(T value) : state_(std::in_place_index<0>, std::move(value)) {}      // NOLINT(google-explicit-constructor)
  Result(Error error) : state_(std::in_place_index<1>, std::move(error)) {}  // NOLINT(google-explicit-constructor)

  [[nodiscard]] bool has_value() const { return state_.index() == 0; }
  explicit operator bool() const { return has_value(); }

  T& value() & { return std::get<0>(state_); }
  const T& value() const& { return std::get<0>(state_); }
  T&& value() && { return std::get<0>(std::move(state_)); }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }

  [[nodiscard]] const Error& error() const { return std::get<1>(state_); }

 private:
  std::variant<T, Error> state_;
};

template <>
class [[nodiscard]] Result<void> {
 public:
  Result() = default;
  Result(Error error) : error_(std::move(error)), ok_(false) {}  // NOLINT(google-explicit-constructor)

  [[nodiscard]] bool has_value() const { return ok_; }
  explicit operator bool() const { return ok_; }
  [[nodiscard]] const Error& error() const { return error_; }

 private:
  Error error_;
  bool ok_ = true;
};

// Early return of the error of a failed Result. Used only inside functions that
// themselves return a Result.
#define STFX_TRY(expr)                   \
  do {                                   \
    auto stfx_try_result_ = (expr);      \
    if (!stfx_try_result_.has_value()) { \
      return stfx_try_result_.error();   \
    }                                    \
  } while (false)

}  // namespace stfx
