#pragma once
// Helpers shared by the FEM core tests.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <random>
#include <vector>

#include "softgrasp/fem/element_kernels.hpp"
#include "softgrasp/fem/mesh.hpp"

namespace softgrasp::fem::test {

/// Nodes whose coordinate `axis` equals `value` (within 1e-12 m).
inline std::vector<Index> nodes_on_plane(const TetMesh& mesh, int axis, double value) {
  std::vector<Index> out;
  for (Index i = 0; i < mesh.num_nodes(); ++i) {
    if (std::abs(mesh.nodes(axis, i) - value) < 1e-12) out.push_back(i);
  }
  return out;
}

/// Nodes on the boundary of the axis-aligned box [lo, hi].
inline std::vector<Index> nodes_on_box_boundary(const TetMesh& mesh, const Eigen::Vector3d& lo,
                                                const Eigen::Vector3d& hi) {
  std::vector<Index> out;
  for (Index i = 0; i < mesh.num_nodes(); ++i) {
    bool on = false;
    for (int a = 0; a < 3; ++a) {
      on = on || std::abs(mesh.nodes(a, i) - lo[a]) < 1e-12 || std::abs(mesh.nodes(a, i) - hi[a]) < 1e-12;
    }
    if (on) out.push_back(i);
  }
  return out;
}

/// A random rotation (deterministic for a seed).
inline Eigen::Matrix3d random_rotation(std::mt19937& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  Eigen::Quaterniond q(g(rng), g(rng), g(rng), g(rng));
  q.normalize();
  return q.toRotationMatrix();
}

/// A well-shaped random tetrahedron (positively oriented), edge ~ `size` m.
inline Matrix34d random_tet(std::mt19937& rng, double size) {
  std::uniform_real_distribution<double> u(-0.25, 0.25);
  Matrix34d X;
  X << 0, 1, 0, 0,  //
      0, 0, 1, 0,   //
      0, 0, 0, 1;
  for (int a = 0; a < 4; ++a) {
    for (int i = 0; i < 3; ++i) X(i, a) += u(rng);
  }
  X *= size;
  const double det = (X.col(1) - X.col(0)).dot((X.col(2) - X.col(0)).cross(X.col(3) - X.col(0)));
  if (det < 0) X.col(1).swap(X.col(2));
  return X;
}

}  // namespace softgrasp::fem::test
