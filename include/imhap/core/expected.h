// Error values for data errors (files, user parameters). Programmer errors are asserts.
#pragma once

#include <cassert>
#include <optional>
#include <string>
#include <utility>
#include <variant>

namespace imhap {

// what kind of problem a data error is
enum class ErrorCode {
  kInvalidArgument,  // a value is malformed or of the wrong type
  kOutOfRange,       // a value is outside its documented range
  kInfeasible,       // values are each valid but together physically impossible
  kParse,            // a file could not be parsed (message carries the position)
  kIo,               // a file could not be read or written
  kNotFound,         // an unknown name (motion, joint, segment, preset)
  kLimit,            // a request exceeds a documented budget (frames, bytes, nesting, work)
};

// A data error: a code and a message that names the field, the value and what is allowed.
struct Error {
  ErrorCode code = ErrorCode::kInvalidArgument;
  std::string message;
};

inline Error MakeError(ErrorCode code, std::string message) { return Error{code, std::move(message)}; }

// Either a value or an Error (std::expected is C++23; this is the subset we need).
template <class T>
class Expected {
 public:
  Expected(T value) : storage_(std::in_place_index<0>, std::move(value)) {}  // NOLINT
  Expected(Error error) : storage_(std::in_place_index<1>, std::move(error)) {}  // NOLINT

  bool has_value() const { return storage_.index() == 0; }
  explicit operator bool() const { return has_value(); }

  T& value() & {
    assert(has_value() && "imhap: Expected::value() called on an error");
    return std::get<0>(storage_);
  }
  const T& value() const& {
    assert(has_value() && "imhap: Expected::value() called on an error");
    return std::get<0>(storage_);
  }
  T&& value() && {
    assert(has_value() && "imhap: Expected::value() called on an error");
    return std::get<0>(std::move(storage_));
  }
  const Error& error() const {
    assert(!has_value() && "imhap: Expected::error() called on a value");
    return std::get<1>(storage_);
  }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }

 private:
  std::variant<T, Error> storage_;
};

// Success or an Error.
class Status {
 public:
  Status() = default;
  Status(Error error) : error_(std::move(error)) {}  // NOLINT
  static Status Ok() { return Status(); }

  bool ok() const { return !error_.has_value(); }
  explicit operator bool() const { return ok(); }
  const Error& error() const {
    assert(!ok() && "imhap: Status::error() called on success");
    return *error_;
  }

 private:
  std::optional<Error> error_;
};

}  // namespace imhap
