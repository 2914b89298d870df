#include "softgrasp/fem/mesh_io.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <string>

#include "softgrasp/core/error.hpp"

namespace softgrasp::fem {

TetMesh read_mesh(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  if (ext == ".msh") return read_gmsh(path);
  if (ext == ".node" || ext == ".ele") return read_tetgen(path);
  throw core::InputError(
      fmt::format("{}: unsupported mesh file type '{}' (expected .msh for Gmsh 2.2/4.1 ASCII, or "
                  ".node/.ele for TetGen)",
                  path.string(), path.extension().string()));
}

}  // namespace softgrasp::fem
