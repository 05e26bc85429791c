#pragma once
// The wire layer's one result shape: a value, or the ApiError that names the field at fault.
// The parsers return it and compose by early return (`if (!r) return r.error();`), so the
// first bad field, in the order a parser reads its input, is the one reported. A client's bad
// input is an answer (HTTP 400, a WebSocket error frame), not an exception.
#include <optional>
#include <string>
#include <utility>
#include <variant>

namespace ik6r::server {

// What the server refuses to read (HTTP 400 / WebSocket "error"), or a reply it refuses to
// send (nonFiniteReply in api.hpp: HTTP 500). `field` is a dotted path ("seed.position[2]").
struct ApiError {
  std::string field;
  std::string message;
};

template <class T> class [[nodiscard]] Parsed {
 public:
  Parsed(T value) : v_(std::in_place_index<0>, std::move(value)) {}      // NOLINT: implicit by design
  Parsed(ApiError error) : v_(std::in_place_index<1>, std::move(error)) {}  // NOLINT: implicit by design

  bool ok() const noexcept { return v_.index() == 0; }
  explicit operator bool() const noexcept { return ok(); }

  // Asking for what is not held is a bug: std::bad_variant_access, which the sessions'
  // last-resort net answers as a 500.
  const T& value() const& { return std::get<0>(v_); }
  T& value() & { return std::get<0>(v_); }
  T&& value() && { return std::get<0>(std::move(v_)); }
  const T& operator*() const& { return value(); }
  T& operator*() & { return value(); }
  T&& operator*() && { return std::move(*this).value(); }
  const T* operator->() const { return &value(); }
  T* operator->() { return &value(); }
  const ApiError& error() const { return std::get<1>(v_); }

 private:
  std::variant<T, ApiError> v_;
};

// A check that yields no value (allowOnly, an object's type): ok, or the error.
template <> class [[nodiscard]] Parsed<void> {
 public:
  Parsed() noexcept = default;
  Parsed(ApiError error) : error_(std::move(error)) {}  // NOLINT: implicit by design

  bool ok() const noexcept { return !error_; }
  explicit operator bool() const noexcept { return ok(); }
  const ApiError& error() const { return error_.value(); }

 private:
  std::optional<ApiError> error_;
};

}  // namespace ik6r::server
