#pragma once
// Structured tetrahedral meshes for tests, validation and benchmarks.

#include <Eigen/Core>

#include "softgrasp/core/error.hpp"
#include "softgrasp/fem/mesh.hpp"

namespace softgrasp::fem {

/// A box [origin, origin + (lx, ly, lz)] (m) divided into nx × ny × nz cubes
/// (cells), each split into 6 tetrahedra along its main diagonal (Kuhn /
/// Freudenthal subdivision; conforming across cells, 6·nx·ny·nz tets,
/// (nx+1)(ny+1)(nz+1) nodes). Node (i, j, k) has internal index
/// i + (nx+1)·(j + (ny+1)·k) and tag index+1. Node groups "xmin", "xmax",
/// "ymin", "ymax", "zmin", "zmax" hold the nodes of each face. The mesh is
/// passed through validate_mesh(). Requires nx, ny, nz ≥ 1 and positive
/// lengths (else core::InputError).
[[nodiscard]] TetMesh make_box_mesh(int nx, int ny, int nz, double lx, double ly, double lz,
                                    const Eigen::Vector3d& origin = Eigen::Vector3d::Zero());

}  // namespace softgrasp::fem
