// JSON as text: request parsing with its limits (UTF-8, depth, duplicate keys), the unknown-key
// rule, integers, error and warning objects, and the last check before a reply leaves.
#include "ik6r/wire/api.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "ik6r/wire/shape_writers.hpp"

namespace ik6r::server {
namespace {

// Depth of [ and { outside strings: a linear scan that refuses deep input before nlohmann
// builds (and allocates) the tree.
int maxNesting(std::string_view text) noexcept {
  int depth = 0, deepest = 0;
  bool in_string = false, escaped = false;
  for (const char c : text) {
    if (in_string) {
      if (escaped) escaped = false;
      else if (c == '\\') escaped = true;
      else if (c == '"') in_string = false;
      continue;
    }
    if (c == '"') in_string = true;
    else if (c == '[' || c == '{') deepest = std::max(deepest, ++depth);
    else if (c == ']' || c == '}') --depth;
  }
  return deepest;
}

}  // namespace

void allowOnly(const Json& obj, const std::string& field, std::initializer_list<std::string_view> known) {
  for (const auto& item : obj.items()) {
    const std::string& key = item.key();
    if (std::find(known.begin(), known.end(), key) != known.end()) continue;
    std::string list;
    for (const std::string_view k : known) list.append(list.empty() ? "" : ", ").append(k);
    // An empty name is named as JSON spells it, so that the error still says which field.
    const std::string name = key.empty() ? std::string("\"\"") : key;
    throw ApiError(field.empty() ? name : field + "." + name,
                   list.empty() ? "unknown field (this object takes none)" : "unknown field; known here: " + list);
  }
}

Json errorJson(const std::string& field, const std::string& message) {
  return {{"error", {{"field", field}, {"message", message}}}};
}

Json errorCodeJson(ErrorCode code, const std::string& message) {
  return treeOf([&](auto& w) { writeErrorCode(w, code.val, code.name, message); });
}

Json warningJson(const std::string& code, const std::string& message, std::optional<double> value,
                 std::optional<int> joint) {
  return treeOf([&](auto& w) { writeWarning(w, code, message, value, joint); });
}

std::size_t firstInvalidUtf8(std::string_view text) noexcept {
  const auto* s = reinterpret_cast<const unsigned char*>(text.data());
  const std::size_t n = text.size();
  std::size_t i = 0;
  while (i < n) {
    const unsigned c = s[i];
    if (c < 0x80) {
      ++i;
      continue;
    }
    std::size_t len = 0;
    unsigned lo = 0x80, hi = 0xBF;  // the allowed range of the second byte (RFC 3629 section 4)
    if (c >= 0xC2 && c <= 0xDF) len = 2;
    else if (c == 0xE0) len = 3, lo = 0xA0;
    else if (c >= 0xE1 && c <= 0xEC) len = 3;
    else if (c == 0xED) len = 3, hi = 0x9F;
    else if (c >= 0xEE && c <= 0xEF) len = 3;
    else if (c == 0xF0) len = 4, lo = 0x90;
    else if (c >= 0xF1 && c <= 0xF3) len = 4;
    else if (c == 0xF4) len = 4, hi = 0x8F;
    else return i;
    if (i + len > n) return i;
    if (s[i + 1] < lo || s[i + 1] > hi) return i;
    for (std::size_t k = 2; k < len; ++k)
      if (s[i + k] < 0x80 || s[i + k] > 0xBF) return i;
    i += len;
  }
  return std::string_view::npos;
}

std::string printable(std::string_view text) {
  static const char* const hex = "0123456789abcdef";
  std::string out;
  out.reserve(text.size());
  for (const char ch : text) {
    const auto c = static_cast<unsigned char>(ch);
    if (c >= 0x20 && c < 0x7F) {
      out.push_back(ch);
    } else {
      out.append("\\x");
      out.push_back(hex[c >> 4]);
      out.push_back(hex[c & 15]);
    }
  }
  return out;
}

std::string toWire(const Json& j) { return j.dump(-1, ' ', false, Json::error_handler_t::replace); }

Json parseRequest(std::string_view text) {
  if (const std::size_t bad = firstInvalidUtf8(text); bad != std::string_view::npos)
    throw ApiError("body", "not UTF-8: byte " + std::to_string(bad) + " (" + printable(text.substr(bad, 1)) +
                               ") breaks the encoding");
  if (maxNesting(text) > kMaxJsonDepth)
    throw ApiError("body", "JSON nested deeper than " + std::to_string(kMaxJsonDepth) + " levels");
  // nlohmann keeps the last of two equal keys without a word; a client that sends
  // {"live": false, ..., "live": true} must hear that, not get either value silently. The
  // callback sees each key as it is read; one set of keys per open object.
  std::vector<std::vector<std::string>> open_objects;
  std::string duplicate;
  const Json::parser_callback_t no_duplicates = [&](int, Json::parse_event_t event, Json& parsed) {
    if (!duplicate.empty()) return false;
    switch (event) {
      case Json::parse_event_t::object_start: open_objects.emplace_back(); break;
      case Json::parse_event_t::object_end:
        if (!open_objects.empty()) open_objects.pop_back();
        break;
      case Json::parse_event_t::key: {
        if (open_objects.empty() || !parsed.is_string()) break;
        auto& keys = open_objects.back();
        const auto& k = parsed.get_ref<const std::string&>();
        if (std::find(keys.begin(), keys.end(), k) != keys.end()) duplicate = k;
        else keys.push_back(k);
        break;
      }
      default: break;
    }
    return true;
  };
  Json j;
  try {
    j = Json::parse(text.begin(), text.end(), no_duplicates);
  } catch (const Json::out_of_range& e) {
    throw ApiError("body", "number out of range: " + printable(e.what()));
  } catch (const Json::exception& e) {
    throw ApiError("body", "invalid JSON: " + printable(e.what()));
  }
  if (!duplicate.empty()) throw ApiError(duplicate, "key given twice in one object");
  if (!j.is_object()) throw ApiError("body", std::string("must be a JSON object, not ") + j.type_name());
  return j;
}

std::int64_t parseInteger(const Json& j, const std::string& field, std::int64_t lo, std::int64_t hi) {
  const std::string range = "an integer " + std::to_string(lo) + ".." + std::to_string(hi);
  if (!j.is_number_integer()) throw ApiError(field, "must be " + range + ", not " + (j.is_number() ? "a fraction" : j.type_name()));
  if (j.is_number_unsigned()) {
    const std::uint64_t u = j.get<std::uint64_t>();
    if (hi < 0 || u > static_cast<std::uint64_t>(hi)) throw ApiError(field, std::to_string(u) + " is outside " + range);
    return static_cast<std::int64_t>(u);
  }
  const std::int64_t v = j.get<std::int64_t>();
  if (v < lo || v > hi) throw ApiError(field, std::to_string(v) + " is outside " + range);
  return v;
}

void requireFinite(const Json& j) {
  if (j.is_number_float()) {
    if (!std::isfinite(j.get<double>())) throw std::logic_error("non-finite number in a reply");
  } else if (j.is_structured()) {
    for (const auto& v : j) requireFinite(v);
  }
}

}  // namespace ik6r::server
