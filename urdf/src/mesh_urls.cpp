#include <filesystem>
#include <string>
#include <vector>

#include "ik6r/urdf/urdf_arm.hpp"

namespace ik6r::urdf {

namespace {
namespace fs = std::filesystem;

// The mesh's path under the mesh root, or empty when it names something else.
std::string relativePath(const std::string& uri, const fs::path& root) {
  constexpr std::string_view kPackage = "package://", kFile = "file://";
  if (uri.rfind(kPackage, 0) == 0) return uri.substr(kPackage.size());
  if (uri.rfind(kFile, 0) == 0) {
    std::error_code ec;
    const fs::path abs = fs::weakly_canonical(fs::path(uri.substr(kFile.size())), ec);
    const fs::path rel = ec ? fs::path() : abs.lexically_relative(fs::weakly_canonical(root, ec));
    return rel.empty() || *rel.begin() == ".." ? std::string() : rel.generic_string();
  }
  if (uri.find("://") != std::string::npos) return {};
  return uri;
}
}  // namespace

std::vector<MeshVisual> servedMeshes(const std::vector<MeshVisual>& meshes, const std::string& mesh_root,
                                     std::vector<std::string>& skipped) {
  std::vector<MeshVisual> out;
  for (const MeshVisual& m : meshes) {
    const std::string rel = mesh_root.empty() ? std::string() : relativePath(m.uri, mesh_root);
    std::error_code ec;
    const fs::path file = fs::path(mesh_root) / rel;
    const bool inside = !rel.empty() && rel.find("..") == std::string::npos && fs::is_regular_file(file, ec);
    if (!inside) {
      skipped.push_back(m.uri + (mesh_root.empty() ? " (no --mesh-root)" : " (not a file under " + mesh_root + ")"));
      continue;
    }
    MeshVisual served = m;
    served.uri = "/meshes/" + rel;
    out.push_back(served);
  }
  return out;
}

}  // namespace ik6r::urdf
