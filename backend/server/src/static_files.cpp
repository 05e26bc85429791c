#include "ik6r/server/static_files.hpp"

#include <cctype>
#include <string>
#include <system_error>

namespace ik6r::server {
namespace {

int hexValue(char c) noexcept {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

std::optional<std::string> percentDecode(std::string_view s) {
  std::string out;
  out.reserve(s.size());
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] != '%') {
      out.push_back(s[i]);
      continue;
    }
    if (i + 2 >= s.size()) return std::nullopt;
    const int hi = hexValue(s[i + 1]), lo = hexValue(s[i + 2]);
    if (hi < 0 || lo < 0) return std::nullopt;
    out.push_back(static_cast<char>(hi * 16 + lo));
    i += 2;
  }
  return out;
}

bool isWithin(const std::filesystem::path& root, const std::filesystem::path& p) {
  auto r = root.begin();
  auto q = p.begin();
  for (; r != root.end(); ++r, ++q)
    if (q == p.end() || *r != *q) return false;
  return true;
}

}  // namespace

std::optional<std::filesystem::path> resolveStaticPath(const std::filesystem::path& root, std::string_view target) {
  if (root.empty() || target.empty() || target.front() != '/') return std::nullopt;
  const auto query = target.find_first_of("?#");
  const auto decoded = percentDecode(target.substr(0, query));
  if (!decoded) return std::nullopt;
  const std::string& rel = *decoded;
  // Reject anything that a path join could interpret as leaving the root.
  if (rel.find('\0') != std::string::npos || rel.find('\\') != std::string::npos) return std::nullopt;
  std::size_t start = 0;
  while (start <= rel.size()) {
    const auto end = rel.find('/', start);
    const std::string_view seg = std::string_view(rel).substr(start, end == std::string::npos ? std::string::npos : end - start);
    if (seg == "..") return std::nullopt;
    if (end == std::string::npos) break;
    start = end + 1;
  }
  std::error_code ec;
  const std::filesystem::path canonical_root = std::filesystem::canonical(root, ec);
  if (ec) return std::nullopt;
  std::filesystem::path p = canonical_root / std::filesystem::path(rel.substr(1));
  if (std::filesystem::is_directory(p, ec)) p /= "index.html";
  const std::filesystem::path resolved = std::filesystem::canonical(p, ec);
  if (ec || !isWithin(canonical_root, resolved) || !std::filesystem::is_regular_file(resolved, ec)) return std::nullopt;
  return resolved;
}

std::string_view mimeType(const std::filesystem::path& path) noexcept {
  std::string ext = path.extension().string();
  for (auto& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (ext == ".html" || ext == ".htm") return "text/html; charset=utf-8";
  if (ext == ".js" || ext == ".mjs") return "text/javascript; charset=utf-8";
  if (ext == ".css") return "text/css; charset=utf-8";
  if (ext == ".json" || ext == ".map") return "application/json";
  if (ext == ".svg") return "image/svg+xml";
  if (ext == ".png") return "image/png";
  if (ext == ".jpg" || ext == ".jpeg") return "image/jpeg";
  if (ext == ".gif") return "image/gif";
  if (ext == ".ico") return "image/x-icon";
  if (ext == ".wasm") return "application/wasm";
  if (ext == ".txt" || ext == ".md") return "text/plain; charset=utf-8";
  if (ext == ".glb") return "model/gltf-binary";
  if (ext == ".gltf") return "model/gltf+json";
  if (ext == ".stl") return "model/stl";
  if (ext == ".woff2") return "font/woff2";
  return "application/octet-stream";
}

}  // namespace ik6r::server
