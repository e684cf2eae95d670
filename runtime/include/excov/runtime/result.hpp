// Error values for the runtime: nothing a corrupt file or a bad argument can
// do makes an exception escape or the process crash; callers get an Error
// that says what is wrong.
#pragma once

#include <string>
#include <utility>
#include <variant>

namespace excov {

enum class ErrorCode {
  kIo,            // the file could not be opened, sized or mapped
  kInvalidTable,  // verification failed
  kBadArgument,   // yaw bin out of range, state outside the map's key range, ...
  kMismatch,      // table and map disagree (e.g. voxel size)
};

struct Error {
  ErrorCode code;
  std::string message;
};

// T or Error. Small and explicit (C++20 has no std::expected).
template <class T>
class Result {
 public:
  Result(T value) : v_(std::move(value)) {}  // NOLINT: implicit by design
  Result(Error e) : v_(std::move(e)) {}      // NOLINT
  [[nodiscard]] bool ok() const { return v_.index() == 0; }
  explicit operator bool() const { return ok(); }
  [[nodiscard]] T& value() & { return std::get<0>(v_); }
  [[nodiscard]] const T& value() const& { return std::get<0>(v_); }
  [[nodiscard]] T&& value() && { return std::get<0>(std::move(v_)); }
  [[nodiscard]] const Error& error() const { return std::get<1>(v_); }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }

 private:
  std::variant<T, Error> v_;
};

}  // namespace excov
