// JSON as text: request parsing with its limits (UTF-8, depth, duplicate keys), the unknown-key
// rule, integers, error and warning objects, and the last check before a reply leaves.
#include "ik6r/wire/api.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <type_traits>
#include <vector>

#include "ik6r/wire/shape_writers.hpp"
#include "readers.hpp"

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

// nlohmann's SAX interface: builds the tree as Json::parse does, notes the first key given
// twice in one object (nlohmann keeps the last of two equal keys without a word; a client that
// sends {"live": false, ..., "live": true} must hear that, not get either value silently), and
// keeps the parser's own error, whose message Json::parse would only give by throwing it. It
// reads on after a key given twice, so that a syntax error anywhere still comes first.
class RequestReader {
 public:
  bool null() { return put(nullptr); }
  bool boolean(bool v) { return put(v); }
  bool number_integer(Json::number_integer_t v) { return put(v); }
  bool number_unsigned(Json::number_unsigned_t v) { return put(v); }
  bool number_float(Json::number_float_t v, const std::string&) { return put(v); }
  bool string(std::string& v) { return put(std::move(v)); }
  bool binary(Json::binary_t& v) { return put(std::move(v)); }  // not in JSON text
  bool start_object(std::size_t) {
    open_.push_back(&place(Json::object()));
    keys_.emplace_back();
    return true;
  }
  bool key(std::string& k) {
    if (duplicate_.empty()) {
      auto& keys = keys_.back();  // one set of keys per open object
      if (std::find(keys.begin(), keys.end(), k) != keys.end()) duplicate_ = k;
      else keys.push_back(k);
    }
    key_ = std::move(k);
    return true;
  }
  bool end_object() {
    open_.pop_back();
    keys_.pop_back();
    return true;
  }
  bool start_array(std::size_t) {
    open_.push_back(&place(Json::array()));
    return true;
  }
  bool end_array() {
    open_.pop_back();
    return true;
  }
  template <class Exception> bool parse_error(std::size_t, const std::string&, const Exception& e) {
    constexpr bool overflow = std::is_base_of_v<Json::out_of_range, Exception>;
    error_ = ApiError{"body", (overflow ? "number out of range: " : "invalid JSON: ") + printable(e.what())};
    return false;
  }

  // After the parse: the parser's error, else the key given twice, else the tree.
  Parsed<Json> result() && {
    if (error_) return *error_;
    if (!duplicate_.empty()) return ApiError{duplicate_, "key given twice in one object"};
    return std::move(root_);
  }

 private:
  // Where the next value goes (as JsonTreeWriter::place): the root, the end of the open array,
  // or the open object's key. A container's own address does not move when a child is added.
  Json& place(Json v) {
    if (open_.empty()) return root_ = std::move(v);
    Json& top = *open_.back();
    if (top.is_array()) {
      top.push_back(std::move(v));
      return top.back();
    }
    return top[key_] = std::move(v);
  }
  template <class V> bool put(V&& v) {
    place(Json(std::forward<V>(v)));
    return true;
  }

  Json root_;
  std::vector<Json*> open_;
  std::vector<std::vector<std::string>> keys_;
  std::string key_;
  std::string duplicate_;
  std::optional<ApiError> error_;
};

}  // namespace

namespace wire_detail {

Parsed<void> allowOnlyKeys(const Json& obj, const std::string& field, const std::string_view* known, std::size_t count) {
  const std::string_view* const end = known + count;
  for (const auto& item : obj.items()) {
    const std::string& key = item.key();
    if (std::find(known, end, key) != end) continue;
    std::string list;
    for (const std::string_view* k = known; k != end; ++k) list.append(list.empty() ? "" : ", ").append(*k);
    // An empty name is named as JSON spells it, so that the error still says which field.
    const std::string name = key.empty() ? std::string("\"\"") : key;
    return ApiError{field.empty() ? name : field + "." + name,
                    list.empty() ? "unknown field (this object takes none)" : "unknown field; known here: " + list};
  }
  return {};
}

}  // namespace wire_detail

Parsed<void> allowOnly(const Json& obj, const std::string& field, std::initializer_list<std::string_view> known) {
  return wire_detail::allowOnlyKeys(obj, field, known.begin(), known.size());
}

Json errorJson(const std::string& field, const std::string& message) {
  return {{"error", {{"field", field}, {"message", message}}}};
}

Json errorJson(const ApiError& e) { return errorJson(e.field, e.message); }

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

Parsed<Json> parseRequest(std::string_view text) {
  if (const std::size_t bad = firstInvalidUtf8(text); bad != std::string_view::npos)
    return ApiError{"body", "not UTF-8: byte " + std::to_string(bad) + " (" + printable(text.substr(bad, 1)) +
                                ") breaks the encoding"};
  if (maxNesting(text) > kMaxJsonDepth)
    return ApiError{"body", "JSON nested deeper than " + std::to_string(kMaxJsonDepth) + " levels"};
  RequestReader reader;
  (void)Json::sax_parse(text.begin(), text.end(), &reader);
  Parsed<Json> j = std::move(reader).result();
  if (j && !j->is_object()) return ApiError{"body", std::string("must be a JSON object, not ") + j->type_name()};
  return j;
}

Parsed<std::int64_t> parseInteger(const Json& j, const std::string& field, std::int64_t lo, std::int64_t hi) {
  const std::string range = "an integer " + std::to_string(lo) + ".." + std::to_string(hi);
  if (!j.is_number_integer())
    return ApiError{field, "must be " + range + ", not " + (j.is_number() ? "a fraction" : j.type_name())};
  if (j.is_number_unsigned()) {
    const std::uint64_t u = j.get<std::uint64_t>();
    if (hi < 0 || u > static_cast<std::uint64_t>(hi)) return ApiError{field, std::to_string(u) + " is outside " + range};
    return static_cast<std::int64_t>(u);
  }
  const std::int64_t v = j.get<std::int64_t>();
  if (v < lo || v > hi) return ApiError{field, std::to_string(v) + " is outside " + range};
  return v;
}

bool allFinite(const Json& j) noexcept {
  if (j.is_number_float()) return std::isfinite(j.get<double>());
  if (j.is_structured())
    for (const auto& v : j)
      if (!allFinite(v)) return false;
  return true;
}

ApiError nonFiniteReply() { return {"reply", "non-finite number in a reply"}; }

}  // namespace ik6r::server
