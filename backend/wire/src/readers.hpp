#pragma once
// The field readers the wire's parsers share (private to backend/wire/src): each throws
// ApiError naming the field it was given.
#include <algorithm>
#include <cmath>
#include <string>

#include "ik6r/wire/api.hpp"

namespace ik6r::server::wire_detail {

inline const Json& member(const Json& obj, const char* key, const std::string& field) {
  const auto it = obj.find(key);
  if (it == obj.end()) throw ApiError(field + "." + key, "missing");
  return *it;
}

inline void requireObject(const Json& j, const std::string& field) {
  if (!j.is_object()) throw ApiError(field, std::string("must be an object, not ") + j.type_name());
}

// An {x, y, z} object (a position or a jog vector).
inline void requireXyz(const Json& j, const std::string& field) {
  requireObject(j, field);
  allowOnly(j, field, {"x", "y", "z"});
}

inline double number(const Json& j, const std::string& field) {
  if (!j.is_number()) throw ApiError(field, std::string("must be a number, not ") + j.type_name());
  const double v = j.get<double>();
  if (!std::isfinite(v)) throw ApiError(field, "must be finite");
  return v;
}

inline double numberMember(const Json& obj, const char* key, const std::string& field) {
  return number(member(obj, key, field), field + "." + key);
}

inline std::string fmt(double v) {
  Json j = v;
  return j.dump();
}

inline bool finiteJoints(const Joints<double>& q) noexcept {
  return std::all_of(q.begin(), q.end(), [](double v) { return std::isfinite(v); });
}

}  // namespace ik6r::server::wire_detail
