#pragma once
// Geometric figures of a tetrahedral mesh, as `softgrasp mesh-info` prints.

#include "softgrasp/fem/mesh.hpp"

namespace softgrasp::fem {

struct MeshQuality {
  /// Total volume (m^3).
  double volume = 0.0;
  /// Smallest and largest tetrahedron volume (m^3).
  double min_tet_volume = 0.0;
  double max_tet_volume = 0.0;
  /// Smallest and largest dihedral angle over all tetrahedra (degrees);
  /// a regular tetrahedron has 70.53° everywhere.
  double min_dihedral_deg = 0.0;
  double max_dihedral_deg = 0.0;
  /// Aspect ratio: the radius ratio R / (3 r) (R circumradius, r inradius),
  /// normalised so a regular tetrahedron has 1 and larger is worse (each
  /// tetrahedron of a cube's 6-tet Kuhn subdivision has (1+√2)/√3 ≈ 1.394;
  /// slivers go to infinity). Worst (largest) and mean over tetrahedra.
  double max_aspect_ratio = 0.0;
  double mean_aspect_ratio = 0.0;
};

[[nodiscard]] MeshQuality compute_quality(const TetMesh& mesh);

}  // namespace softgrasp::fem
