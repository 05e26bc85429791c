#include "npy.hpp"

#include <cctype>
#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace ik6r::cli {
namespace {

[[noreturn]] void fail(const std::string& path, const std::string& why) { throw std::runtime_error(path + ": " + why); }

// The value after 'key': in the header's dict literal, up to the matching end.
std::string dictValue(const std::string& dict, const std::string& key, const std::string& path) {
  std::size_t k = dict.find("'" + key + "'");
  if (k == std::string::npos) k = dict.find("\"" + key + "\"");
  if (k == std::string::npos) fail(path, "not a .npy header (no '" + key + "')");
  std::size_t colon = dict.find(':', k);
  if (colon == std::string::npos) fail(path, "not a .npy header");
  std::size_t i = colon + 1;
  while (i < dict.size() && std::isspace(static_cast<unsigned char>(dict[i]))) ++i;
  if (i >= dict.size()) fail(path, "not a .npy header");
  std::size_t end;
  if (dict[i] == '(') {
    end = dict.find(')', i);
    if (end == std::string::npos) fail(path, "not a .npy header");
    return dict.substr(i, end - i + 1);
  }
  if (dict[i] == '\'' || dict[i] == '"') {
    end = dict.find(dict[i], i + 1);
    if (end == std::string::npos) fail(path, "not a .npy header");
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

NpyReader::NpyReader(const std::string& path) : path_(path) {
  f_ = std::fopen(path.c_str(), "rb");
  if (!f_) fail(path, std::string("cannot open: ") + std::strerror(errno));
  unsigned char pre[10];
  if (std::fread(pre, 1, 8, f_) != 8 || std::memcmp(pre, "\x93NUMPY", 6) != 0) fail(path, "not a .npy file");
  const int major = pre[6];
  std::size_t len = 0;
  if (major == 1) {
    unsigned char l[2];
    if (std::fread(l, 1, 2, f_) != 2) fail(path, "truncated .npy header");
    len = static_cast<std::size_t>(l[0] | l[1] << 8);
  } else if (major == 2 || major == 3) {
    unsigned char l[4];
    if (std::fread(l, 1, 4, f_) != 4) fail(path, "truncated .npy header");
    len = static_cast<std::size_t>(l[0]) | static_cast<std::size_t>(l[1]) << 8 | static_cast<std::size_t>(l[2]) << 16 |
          static_cast<std::size_t>(l[3]) << 24;
  } else {
    fail(path, ".npy format version " + std::to_string(major) + " is not supported");
  }
  if (len > (1u << 20)) fail(path, ".npy header too long");
  std::string dict(len, '\0');
  if (std::fread(dict.data(), 1, len, f_) != len) fail(path, "truncated .npy header");
  header_.descr = dictValue(dict, "descr", path);
  if (dictValue(dict, "fortran_order", path) != "False") fail(path, "Fortran-order arrays are not supported (save in C order)");
  const std::string shape = dictValue(dict, "shape", path);
  std::size_t i = 1;
  while (i < shape.size()) {
    while (i < shape.size() && (std::isspace(static_cast<unsigned char>(shape[i])) || shape[i] == ',')) ++i;
    if (i >= shape.size() || shape[i] == ')') break;
    if (!std::isdigit(static_cast<unsigned char>(shape[i]))) fail(path, "bad shape " + shape);
    std::size_t v = 0;
    while (i < shape.size() && std::isdigit(static_cast<unsigned char>(shape[i]))) v = v * 10 + static_cast<std::size_t>(shape[i++] - '0');
    header_.shape.push_back(v);
  }
  if (header_.shape.empty()) fail(path, "a scalar, not an array of rows");
  if (header_.descr.size() < 3 || (header_.descr[0] != '<' && header_.descr[0] != '|') || header_.itemSize() == 0)
    fail(path, "dtype '" + header_.descr + "' is not supported (little-endian only)");
  left_ = header_.shape[0];
}

NpyReader::~NpyReader() {
  if (f_) std::fclose(f_);
}

void NpyReader::read(void* out, std::size_t count) {
  if (count > left_) fail(path_, "read past the last row");
  const std::size_t bytes = count * header_.rowItems() * header_.itemSize();
  if (bytes && std::fread(out, 1, bytes, f_) != bytes) fail(path_, "the file is shorter than its header says");
  left_ -= count;
}

NpyWriter::NpyWriter(const std::string& path, const std::string& descr, const std::vector<std::size_t>& shape)
    : path_(path) {
  header_.descr = descr;
  header_.shape = shape;
  f_ = std::fopen(path.c_str(), "wb");
  if (!f_) fail(path, std::string("cannot open for writing: ") + std::strerror(errno));
  std::string dict = "{'descr': '" + descr + "', 'fortran_order': False, 'shape': " + header_.shapeText() + ", }";
  // Version 1.0: magic, version, 2-byte length, the dict padded with spaces to a multiple of 64
  // bytes in all, ending in a newline.
  std::size_t total = 10 + dict.size() + 1;
  dict.append((64 - total % 64) % 64, ' ');
  dict.push_back('\n');
  const std::size_t len = dict.size();
  const unsigned char pre[10] = {0x93, 'N', 'U', 'M', 'P', 'Y', 1, 0, static_cast<unsigned char>(len & 0xff),
                                 static_cast<unsigned char>(len >> 8)};
  if (std::fwrite(pre, 1, 10, f_) != 10 || std::fwrite(dict.data(), 1, len, f_) != len) fail(path, "write failed");
}

NpyWriter::~NpyWriter() {
  if (f_) std::fclose(f_);
}

void NpyWriter::write(const void* data, std::size_t count) {
  const std::size_t bytes = count * header_.rowItems() * header_.itemSize();
  if (bytes && std::fwrite(data, 1, bytes, f_) != bytes) fail(path_, std::string("write failed: ") + std::strerror(errno));
  written_ += count;
}

void NpyWriter::close() {
  if (!f_) return;
  const bool ok = std::fflush(f_) == 0;
  const int rc = std::fclose(f_);
  f_ = nullptr;
  if (!ok || rc != 0) fail(path_, "write failed");
  if (written_ != header_.shape[0])
    fail(path_, std::to_string(written_) + " rows written of " + std::to_string(header_.shape[0]));
}

}  // namespace ik6r::cli
