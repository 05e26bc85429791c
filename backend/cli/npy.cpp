#include "npy.hpp"

#include <cctype>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <utility>

namespace ik6r::cli {
namespace {

Failure unreadable(const std::string& path, const std::string& why) { return usageError(path + ": " + why); }
Failure unwritable(const std::string& path, const std::string& why) { return runFailure(path + ": " + why); }

// The value after 'key': in the header's dict literal, up to the matching end.
Result<std::string> dictValue(const std::string& dict, const std::string& key, const std::string& path) {
  std::size_t k = dict.find("'" + key + "'");
  if (k == std::string::npos) k = dict.find("\"" + key + "\"");
  if (k == std::string::npos) return unreadable(path, "not a .npy header (no '" + key + "')");
  std::size_t colon = dict.find(':', k);
  if (colon == std::string::npos) return unreadable(path, "not a .npy header");
  std::size_t i = colon + 1;
  while (i < dict.size() && std::isspace(static_cast<unsigned char>(dict[i]))) ++i;
  if (i >= dict.size()) return unreadable(path, "not a .npy header");
  std::size_t end;
  if (dict[i] == '(') {
    end = dict.find(')', i);
    if (end == std::string::npos) return unreadable(path, "not a .npy header");
    return dict.substr(i, end - i + 1);
  }
  if (dict[i] == '\'' || dict[i] == '"') {
    end = dict.find(dict[i], i + 1);
    if (end == std::string::npos) return unreadable(path, "not a .npy header");
    return dict.substr(i + 1, end - i - 1);
  }
  end = dict.find_first_of(",}", i);
  std::string v = dict.substr(i, end == std::string::npos ? std::string::npos : end - i);
  while (!v.empty() && std::isspace(static_cast<unsigned char>(v.back()))) v.pop_back();
  return v;
}

}  // namespace

std::size_t NpyHeader::itemSize() const {
  if (descr.size() < 3) return 0;
  return static_cast<std::size_t>(std::strtoul(descr.c_str() + 2, nullptr, 10));
}

std::size_t NpyHeader::rowItems() const {
  std::size_t n = 1;
  for (std::size_t i = 1; i < shape.size(); ++i) n *= shape[i];
  return n;
}

std::string NpyHeader::shapeText() const {
  std::string s = "(";
  for (std::size_t i = 0; i < shape.size(); ++i) s += (i ? ", " : "") + std::to_string(shape[i]);
  return s + (shape.size() == 1 ? ",)" : ")");
}

Result<NpyReader> NpyReader::open(const std::string& path) {
  NpyReader r(path);
  r.f_ = std::fopen(path.c_str(), "rb");
  if (!r.f_) return unreadable(path, std::string("cannot open: ") + std::strerror(errno));
  if (const Result<> header = r.readHeader(); !header) return header.failure();
  return Result<NpyReader>(std::move(r));
}

Result<> NpyReader::readHeader() {
  const std::string& path = path_;
  unsigned char pre[10];
  if (std::fread(pre, 1, 8, f_) != 8 || std::memcmp(pre, "\x93NUMPY", 6) != 0) return unreadable(path, "not a .npy file");
  const int major = pre[6];
  std::size_t len = 0;
  if (major == 1) {
    unsigned char l[2];
    if (std::fread(l, 1, 2, f_) != 2) return unreadable(path, "truncated .npy header");
    len = static_cast<std::size_t>(l[0] | l[1] << 8);
  } else if (major == 2 || major == 3) {
    unsigned char l[4];
    if (std::fread(l, 1, 4, f_) != 4) return unreadable(path, "truncated .npy header");
    len = static_cast<std::size_t>(l[0]) | static_cast<std::size_t>(l[1]) << 8 | static_cast<std::size_t>(l[2]) << 16 |
          static_cast<std::size_t>(l[3]) << 24;
  } else {
    return unreadable(path, ".npy format version " + std::to_string(major) + " is not supported");
  }
  if (len > (1u << 20)) return unreadable(path, ".npy header too long");
  std::string dict(len, '\0');
  if (std::fread(dict.data(), 1, len, f_) != len) return unreadable(path, "truncated .npy header");
  const Result<std::string> descr = dictValue(dict, "descr", path);
  if (!descr) return descr.failure();
  header_.descr = *descr;
  const Result<std::string> fortran = dictValue(dict, "fortran_order", path);
  if (!fortran) return fortran.failure();
  if (*fortran != "False") return unreadable(path, "Fortran-order arrays are not supported (save in C order)");
  const Result<std::string> shape_value = dictValue(dict, "shape", path);
  if (!shape_value) return shape_value.failure();
  const std::string& shape = *shape_value;
  std::size_t i = 1;
  while (i < shape.size()) {
    while (i < shape.size() && (std::isspace(static_cast<unsigned char>(shape[i])) || shape[i] == ',')) ++i;
    if (i >= shape.size() || shape[i] == ')') break;
    if (!std::isdigit(static_cast<unsigned char>(shape[i]))) return unreadable(path, "bad shape " + shape);
    std::size_t v = 0;
    while (i < shape.size() && std::isdigit(static_cast<unsigned char>(shape[i]))) v = v * 10 + static_cast<std::size_t>(shape[i++] - '0');
    header_.shape.push_back(v);
  }
  if (header_.shape.empty()) return unreadable(path, "a scalar, not an array of rows");
  if (header_.descr.size() < 3 || (header_.descr[0] != '<' && header_.descr[0] != '|') || header_.itemSize() == 0)
    return unreadable(path, "dtype '" + header_.descr + "' is not supported (little-endian only)");
  left_ = header_.shape[0];
  return Done{};
}

NpyReader::NpyReader(NpyReader&& other) noexcept
    : path_(std::move(other.path_)), f_(std::exchange(other.f_, nullptr)), header_(std::move(other.header_)), left_(other.left_) {}

NpyReader::~NpyReader() {
  if (f_) std::fclose(f_);
}

Result<> NpyReader::read(void* out, std::size_t count) {
  if (count > left_) return unreadable(path_, "read past the last row");
  const std::size_t bytes = count * header_.rowItems() * header_.itemSize();
  if (bytes && std::fread(out, 1, bytes, f_) != bytes) return unreadable(path_, "the file is shorter than its header says");
  left_ -= count;
  return Done{};
}

Result<NpyWriter> NpyWriter::create(const std::string& path, const std::string& descr, const std::vector<std::size_t>& shape) {
  NpyWriter w(path);
  w.header_.descr = descr;
  w.header_.shape = shape;
  w.f_ = std::fopen(path.c_str(), "wb");
  if (!w.f_) return unwritable(path, std::string("cannot open for writing: ") + std::strerror(errno));
  std::string dict = "{'descr': '" + descr + "', 'fortran_order': False, 'shape': " + w.header_.shapeText() + ", }";
  // Version 1.0: magic, version, 2-byte length, the dict padded with spaces to a multiple of 64
  // bytes in all, ending in a newline.
  std::size_t total = 10 + dict.size() + 1;
  dict.append((64 - total % 64) % 64, ' ');
  dict.push_back('\n');
  const std::size_t len = dict.size();
  const unsigned char pre[10] = {0x93, 'N', 'U', 'M', 'P', 'Y', 1, 0, static_cast<unsigned char>(len & 0xff),
                                 static_cast<unsigned char>(len >> 8)};
  if (std::fwrite(pre, 1, 10, w.f_) != 10 || std::fwrite(dict.data(), 1, len, w.f_) != len) return unwritable(path, "write failed");
  return Result<NpyWriter>(std::move(w));
}

NpyWriter::NpyWriter(NpyWriter&& other) noexcept
    : path_(std::move(other.path_)), f_(std::exchange(other.f_, nullptr)), header_(std::move(other.header_)), written_(other.written_) {}

NpyWriter::~NpyWriter() {
  if (f_) std::fclose(f_);
}

Result<> NpyWriter::write(const void* data, std::size_t count) {
  const std::size_t bytes = count * header_.rowItems() * header_.itemSize();
  if (bytes && std::fwrite(data, 1, bytes, f_) != bytes) return unwritable(path_, std::string("write failed: ") + std::strerror(errno));
  written_ += count;
  return Done{};
}

Result<> NpyWriter::close() {
  if (!f_) return Done{};
  const bool ok = std::fflush(f_) == 0;
  const int rc = std::fclose(f_);
  f_ = nullptr;
  if (!ok || rc != 0) return unwritable(path_, "write failed");
  if (written_ != header_.shape[0])
    return unwritable(path_, std::to_string(written_) + " rows written of " + std::to_string(header_.shape[0]));
  return Done{};
}

}  // namespace ik6r::cli
