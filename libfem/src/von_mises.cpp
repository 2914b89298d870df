#include "softgrasp/fem/von_mises.hpp"

#include <fmt/format.h>

#include "softgrasp/core/error.hpp"
#include "softgrasp/fem/element_kernels.hpp"

namespace softgrasp::fem {

std::vector<double> von_mises_stress(const TetMesh& mesh, const MaterialParams& material,
                                     const Eigen::Matrix3Xd& displacement) {
  if (displacement.cols() != mesh.num_nodes()) {
    throw core::InputError(fmt::format("von_mises_stress: {} displacement columns for {} nodes",
                                       displacement.cols(), mesh.num_nodes()));
  }
  std::vector<double> out(mesh.tets.size());
  for (std::size_t t = 0; t < mesh.tets.size(); ++t) {
    Matrix34d X;
    Matrix34d x;
    for (int a = 0; a < 4; ++a) {
      const Index v = mesh.tets[t][static_cast<std::size_t>(a)];
      X.col(a) = mesh.nodes.col(v);
      x.col(a) = X.col(a) + displacement.col(v);
    }
    out[t] = von_mises(cauchy_stress(compute_rest_data(X), x, material));
  }
  return out;
}

bool von_mises_stress(const Model& model, const Workspace& ws, std::span<double> out) noexcept {
  if (out.size() != static_cast<std::size_t>(model.num_tets())) return false;
  const TetMesh& mesh = model.mesh();
  for (std::size_t t = 0; t < mesh.tets.size(); ++t) {
    Matrix34d x;
    for (int a = 0; a < 4; ++a) x.col(a) = ws.positions().col(mesh.tets[t][static_cast<std::size_t>(a)]);
    out[t] = von_mises(cauchy_stress(model.rest(static_cast<Index>(t)), x, model.material()));
  }
  return true;
}

}  // namespace softgrasp::fem
