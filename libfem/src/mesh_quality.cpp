#include "softgrasp/fem/mesh_quality.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <limits>
#include <numbers>

namespace softgrasp::fem {

namespace {

struct TetFigures {
  double volume;
  double min_dihedral;  // radians
  double max_dihedral;
  double radius_ratio;  // R / (3 r)
};

TetFigures tet_figures(const Eigen::Vector3d& x0, const Eigen::Vector3d& x1, const Eigen::Vector3d& x2,
                       const Eigen::Vector3d& x3) {
  const std::array<Eigen::Vector3d, 4> x{x0, x1, x2, x3};
  // Outward area vectors of the faces opposite each node (for positive
  // orientation; the dihedral angles do not depend on the sign convention as
  // long as all four use the same one).
  std::array<Eigen::Vector3d, 4> n;
  n[0] = 0.5 * (x[2] - x[1]).cross(x[3] - x[1]);
  n[1] = 0.5 * (x[3] - x[0]).cross(x[2] - x[0]);
  n[2] = 0.5 * (x[1] - x[0]).cross(x[3] - x[0]);
  n[3] = 0.5 * (x[2] - x[0]).cross(x[1] - x[0]);

  const Eigen::Vector3d a = x1 - x0;
  const Eigen::Vector3d b = x2 - x0;
  const Eigen::Vector3d c = x3 - x0;
  const double six_volume = a.dot(b.cross(c));

  TetFigures f{six_volume / 6.0, std::numeric_limits<double>::infinity(), 0.0, 0.0};
  for (std::size_t i = 0; i < 4; ++i) {
    for (std::size_t j = i + 1; j < 4; ++j) {
      // Interior dihedral angle at the edge shared by faces i and j.
      const double cosine = std::clamp(-n[i].dot(n[j]) / (n[i].norm() * n[j].norm()), -1.0, 1.0);
      const double angle = std::acos(cosine);
      f.min_dihedral = std::min(f.min_dihedral, angle);
      f.max_dihedral = std::max(f.max_dihedral, angle);
    }
  }
  const double total_area = n[0].norm() + n[1].norm() + n[2].norm() + n[3].norm();
  const double inradius = std::abs(six_volume) / 2.0 / total_area;  // 3 V / A
  const double circumradius =
      (a.squaredNorm() * b.cross(c) + b.squaredNorm() * c.cross(a) + c.squaredNorm() * a.cross(b)).norm() /
      (2.0 * std::abs(six_volume));
  f.radius_ratio = circumradius / (3.0 * inradius);
  return f;
}

}  // namespace

MeshQuality compute_quality(const TetMesh& mesh) {
  MeshQuality q;
  if (mesh.tets.empty()) return q;
  q.min_tet_volume = std::numeric_limits<double>::infinity();
  q.max_tet_volume = -std::numeric_limits<double>::infinity();
  q.min_dihedral_deg = std::numeric_limits<double>::infinity();
  q.max_dihedral_deg = 0.0;
  double sum_ratio = 0.0;
  constexpr double kDeg = 180.0 / std::numbers::pi;
  for (const auto& t : mesh.tets) {
    const TetFigures f =
        tet_figures(mesh.nodes.col(t[0]), mesh.nodes.col(t[1]), mesh.nodes.col(t[2]), mesh.nodes.col(t[3]));
    q.volume += f.volume;
    q.min_tet_volume = std::min(q.min_tet_volume, f.volume);
    q.max_tet_volume = std::max(q.max_tet_volume, f.volume);
    q.min_dihedral_deg = std::min(q.min_dihedral_deg, f.min_dihedral * kDeg);
    q.max_dihedral_deg = std::max(q.max_dihedral_deg, f.max_dihedral * kDeg);
    q.max_aspect_ratio = std::max(q.max_aspect_ratio, f.radius_ratio);
    sum_ratio += f.radius_ratio;
  }
  q.mean_aspect_ratio = sum_ratio / static_cast<double>(mesh.tets.size());
  return q;
}

}  // namespace softgrasp::fem
