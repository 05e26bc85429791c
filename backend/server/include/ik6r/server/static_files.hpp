#pragma once
// Static files for the page: request target -> a file under the web root, never outside it.
#include <filesystem>
#include <optional>
#include <string_view>

namespace ik6r::server {

// The file a GET of `target` serves: percent-decoded, query dropped, "/" and directories
// mapped to index.html. nullopt for anything that could leave the root (.., NUL, backslash,
// a symlink pointing out) or that is not a regular file.
std::optional<std::filesystem::path> resolveStaticPath(const std::filesystem::path& root, std::string_view target);

// Content-Type by extension; application/octet-stream when unknown.
std::string_view mimeType(const std::filesystem::path& path) noexcept;

}  // namespace ik6r::server
