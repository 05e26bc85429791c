#pragma once
// A minimal streaming JSON writer for the hot replies (/ik, WebSocket `ik`): building an
// nlohmann tree for 8 slots costs ~10x the IK itself. Numbers use the shortest round-trip
// form (std::to_chars), so a reply parses back to exactly the doubles the solver produced.
// A non-finite number is written as null and marks the text (allFinite() turns false): such
// a text is no reply, and its caller answers that failure instead of sending it.
#include <charconv>
#include <string>
#include <string_view>

namespace ik6r::server {

class JsonWriter {
 public:
  explicit JsonWriter(std::size_t reserve = 4096) { out_.reserve(reserve); }

  JsonWriter& beginObject() { return open('{'); }
  JsonWriter& endObject() { return close('}'); }
  JsonWriter& beginArray() { return open('['); }
  JsonWriter& endArray() { return close(']'); }

  JsonWriter& key(std::string_view k) {
    separator();
    string(k);
    out_.push_back(':');
    after_key_ = true;
    return *this;
  }
  JsonWriter& value(double v) {
    separator();
    if (!(v - v == 0)) {
      all_finite_ = false;
      out_.append("null");
      return *this;
    }
    char buf[32];
    const auto r = std::to_chars(buf, buf + sizeof buf, v);
    std::string_view s(buf, static_cast<std::size_t>(r.ptr - buf));
    out_.append(s);
    // Keep integral doubles recognisable as floats, as nlohmann does ("1.0").
    if (s.find_first_of(".eE") == std::string_view::npos) out_.append(".0");
    return *this;
  }
  JsonWriter& value(long long v) {
    separator();
    char buf[24];
    const auto r = std::to_chars(buf, buf + sizeof buf, v);
    out_.append(buf, static_cast<std::size_t>(r.ptr - buf));
    return *this;
  }
  JsonWriter& value(int v) { return value(static_cast<long long>(v)); }
  JsonWriter& value(bool v) {
    separator();
    out_.append(v ? "true" : "false");
    return *this;
  }
  JsonWriter& value(std::string_view s) {
    separator();
    string(s);
    return *this;
  }
  JsonWriter& value(const char* s) { return value(std::string_view(s)); }
  JsonWriter& null() {
    separator();
    out_.append("null");
    return *this;
  }
  // Already serialised JSON (e.g. a small nlohmann value's dump()).
  JsonWriter& raw(std::string_view json) {
    separator();
    out_.append(json);
    return *this;
  }

  const std::string& str() const noexcept { return out_; }
  // False once a number that is not finite was written (as null): the text is no reply.
  bool allFinite() const noexcept { return all_finite_; }
  std::string take() noexcept { return std::move(out_); }

 private:
  JsonWriter& open(char c) {
    separator();
    out_.push_back(c);
    first_ = true;
    return *this;
  }
  JsonWriter& close(char c) {
    out_.push_back(c);
    first_ = false;
    return *this;
  }
  void separator() {
    if (after_key_) {
      after_key_ = false;
      return;
    }
    if (!first_) {
      if (!out_.empty()) out_.push_back(',');
    }
    first_ = false;
  }
  void string(std::string_view s) {
    static const char* const hex = "0123456789abcdef";
    out_.push_back('"');
    for (const char ch : s) {
      const auto c = static_cast<unsigned char>(ch);
      if (c == '"' || c == '\\') {
        out_.push_back('\\');
        out_.push_back(ch);
      } else if (c < 0x20) {
        out_.append("\\u00");
        out_.push_back(hex[c >> 4]);
        out_.push_back(hex[c & 15]);
      } else {
        out_.push_back(ch);
      }
    }
    out_.push_back('"');
  }

  std::string out_;
  bool first_ = true;
  bool after_key_ = false;
  bool all_finite_ = true;
};

}  // namespace ik6r::server
