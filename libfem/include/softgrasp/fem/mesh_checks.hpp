#pragma once
// Load-time mesh checks. validate_mesh() (declared in mesh.hpp, where the
// list of checks is) runs them all; readers use the overload below so that
// each error also names the line of the offending node or element:
//
//   liver.msh:1234: element 77 is inverted (signed volume -3.1e-09 m^3, ...)
//
// Every check throws core::InputError; none of them crashes on bad input.

#include <cstdint>
#include <string>
#include <vector>

#include "softgrasp/core/error.hpp"
#include "softgrasp/fem/mesh.hpp"

namespace softgrasp::fem {

/// Where each node and tetrahedron of a mesh came from. Either vector may be
/// empty (then only the file is named); otherwise it is aligned with the
/// mesh's nodes or tets. Line numbers are 1-based.
struct MeshSourceMap {
  /// File the nodes were read from (defaults to mesh.source when empty).
  std::string node_file;
  std::vector<std::int64_t> node_lines;
  /// File the tetrahedra were read from (defaults to mesh.source when empty).
  std::string tet_file;
  std::vector<std::int64_t> tet_lines;
};

/// validate_mesh() with line numbers in its messages.
void validate_mesh(TetMesh& mesh, const MeshValidationOptions& options, const MeshSourceMap& where);

}  // namespace softgrasp::fem
