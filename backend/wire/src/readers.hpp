#pragma once
// The field readers the wire's parsers share (private to backend/wire/src): each returns what
// it read or the ApiError naming the field it was given.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <string>
#include <string_view>

#include "ik6r/wire/api.hpp"

namespace ik6r::server::wire_detail {

// allowOnly over `count` known keys (json_text.cpp): the one behind allowOnly's list and the
// fixed objects of numberObject.
Parsed<void> allowOnlyKeys(const Json& obj, const std::string& field, const std::string_view* known, std::size_t count);

inline Parsed<const Json*> member(const Json& obj, std::string_view key, const std::string& field) {
  const auto it = obj.find(key);
  if (it == obj.end()) return ApiError{field + "." + std::string(key), "missing"};
  return &*it;
}

inline Parsed<void> requireObject(const Json& j, const std::string& field) {
  if (!j.is_object()) return ApiError{field, std::string("must be an object, not ") + j.type_name()};
  return {};
}

inline Parsed<double> number(const Json& j, const std::string& field) {
  if (!j.is_number()) return ApiError{field, std::string("must be a number, not ") + j.type_name()};
  const double v = j.get<double>();
  if (!std::isfinite(v)) return ApiError{field, "must be finite"};
  return v;
}

inline Parsed<double> numberMember(const Json& obj, std::string_view key, const std::string& field) {
  const Parsed<const Json*> m = member(obj, key, field);
  if (!m) return m.error();
  return number(**m, field + "." + std::string(key));
}

// An object of exactly these number members ({x, y, z}, {roll, pitch, yaw}, ...): first that
// it is an object, then that it holds no other key, then each number in the order of `keys`.
template <std::size_t N>
Parsed<std::array<double, N>> numberObject(const Json& j, const std::string& field,
                                           const std::array<std::string_view, N>& keys) {
  if (const Parsed<void> object = requireObject(j, field); !object) return object.error();
  if (const Parsed<void> known = allowOnlyKeys(j, field, keys.data(), N); !known) return known.error();
  std::array<double, N> values{};
  for (std::size_t i = 0; i < N; ++i) {
    const Parsed<double> v = numberMember(j, keys[i], field);
    if (!v) return v.error();
    values[i] = *v;
  }
  return values;
}

// A position or a jog vector.
inline constexpr std::array<std::string_view, 3> kXyzKeys{"x", "y", "z"};

inline Parsed<Vec3<double>> xyzObject(const Json& j, const std::string& field) {
  const Parsed<std::array<double, 3>> v = numberObject(j, field, kXyzKeys);
  if (!v) return v.error();
  return Vec3<double>{(*v)[0], (*v)[1], (*v)[2]};
}

inline std::string fmt(double v) {
  Json j = v;
  return j.dump();
}

inline bool finiteJoints(const Joints<double>& q) noexcept {
  return std::all_of(q.begin(), q.end(), [](double v) { return std::isfinite(v); });
}

}  // namespace ik6r::server::wire_detail
