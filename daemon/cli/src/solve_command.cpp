// `softgrasp solve`: a static nonlinear forward solve of a scene under nodal
// forces, with a summary on stdout and optional VTU / CSV output.

#include <fmt/core.h>

#include <charconv>
#include <chrono>
#include <ostream>
#include <string_view>

#include "commands.hpp"
#include "option_range.hpp"
#include "option_ranges.hpp"
#include "output_file.hpp"
#include "softgrasp/core/error.hpp"
#include "softgrasp/fem/mesh_io.hpp"
#include "softgrasp/fem/scene.hpp"
#include "softgrasp/fem/static_solver.hpp"
#include "softgrasp/fem/von_mises.hpp"

namespace softgrasp::cli {
namespace {

/// Parses "TAG:FX,FY,FZ" into a force on the node with that mesh tag.
fem::NodalForce parse_load(const std::string& spec, const fem::TetMesh& mesh) {
  const auto fail = [&](std::string_view why) -> fem::NodalForce {
    throw core::InputError(fmt::format("--load '{}': {} (expected TAG:FX,FY,FZ, forces in N)", spec, why));
  };
  const auto colon = spec.find(':');
  if (colon == std::string::npos) return fail("no ':' between the node tag and the force");
  fem::Tag tag = 0;
  {
    const std::string_view t(spec.data(), colon);
    auto [ptr, ec] = std::from_chars(t.data(), t.data() + t.size(), tag);
    if (ec != std::errc() || ptr != t.data() + t.size()) return fail("the node tag is not an integer");
  }
  const auto node = mesh.node_index(tag);
  if (!node) return fail(fmt::format("node tag {} is not in the mesh {}", tag, mesh.source));

  fem::NodalForce load;
  load.node = *node;
  std::string_view rest(spec);
  rest.remove_prefix(colon + 1);
  for (int axis = 0; axis < 3; ++axis) {
    const auto comma = rest.find(',');
    if ((axis < 2) == (comma == std::string_view::npos)) {
      return fail("the force needs three numbers separated by ','");
    }
    const std::string_view component = axis < 2 ? rest.substr(0, comma) : rest;
    const auto value = parse_in_range(component, ranges::kForce);
    if (!value) return fail(fmt::format("F{}: {}", "XYZ"[axis], value.error()));
    load.force[axis] = *value;
    if (axis < 2) rest.remove_prefix(comma + 1);
  }
  return load;
}

void write_csv(const std::filesystem::path& path, const fem::TetMesh& mesh, const Eigen::Matrix3Xd& u) {
  write_output_file(path, "--csv", [&](std::ostream& out) {
    out << "tag,ux,uy,uz\n";
    for (fem::Index i = 0; i < mesh.num_nodes(); ++i) {
      out << fmt::format("{},{:.12e},{:.12e},{:.12e}\n", mesh.node_tags[static_cast<std::size_t>(i)], u(0, i),
                         u(1, i), u(2, i));
    }
  });
}

}  // namespace

int run_solve(const SolveOptions& options) {
  try {
    // The outputs first: a path that cannot be written fails before the solve.
    if (options.vtu_out) check_output_file(*options.vtu_out, "--out");
    if (options.csv_out) check_output_file(*options.csv_out, "--csv");
    fem::Scene scene = fem::load_scene(options.scene);
    if (options.material) scene.material.model = *options.material;
    fem::Loads loads;
    for (const std::string& spec : options.loads) loads.forces.push_back(parse_load(spec, scene.mesh));

    fem::StaticSettings settings;
    if (options.load_steps > 0) settings.load_steps = options.load_steps;

    fmt::print("scene            {} ({})\n", scene.name, scene.path.string());
    fmt::print("mesh             {}: {} nodes, {} tetrahedra, {} fixed nodes\n", scene.mesh_path.string(),
               scene.mesh.num_nodes(), scene.mesh.num_tets(), scene.fixed_nodes.size());
    fmt::print("material         {}, E = {:.4g} Pa, nu = {:.3g}\n", fem::to_string(scene.material.model),
               scene.material.young_modulus, scene.material.poisson_ratio);

    const auto start = std::chrono::steady_clock::now();
    const fem::StaticResult result =
        fem::solve_static(scene.mesh, scene.material, scene.fixed_nodes, loads, settings);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

    fmt::print("solve            {} after {} Newton iterations, {} load steps, {} step cuts, {:.1f} ms\n",
               fem::to_string(result.status), result.total_iterations, result.steps.size(), result.step_cuts,
               seconds * 1e3);
    fmt::print("residual         {:.3e} N (relative {:.3e})\n", result.residual_norm,
               result.relative_residual);
    if (!result.converged()) fmt::print(stderr, "softgrasp solve: {}\n", result.message);

    Eigen::Index worst = 0;
    const double max_u = result.displacement.colwise().norm().maxCoeff(&worst);
    fmt::print("max displacement {:.6e} m at node {}\n", max_u,
               scene.mesh.node_tags[static_cast<std::size_t>(worst)]);
    for (const fem::NodalForce& f : loads.forces) {
      const auto tag = scene.mesh.node_tags[static_cast<std::size_t>(f.node)];
      const Eigen::Vector3d u = result.displacement.col(f.node);
      fmt::print("loaded node {:<6} u = ({:+.6e}, {:+.6e}, {:+.6e}) m\n", tag, u.x(), u.y(), u.z());
    }

    if (options.vtu_out) {
      const std::vector<double> stress =
          fem::von_mises_stress(scene.mesh, scene.material, result.displacement);
      fem::write_vtu(*options.vtu_out, scene.mesh, &result.displacement, stress);
      fmt::print("wrote            {} (displacement, von Mises stress)\n", options.vtu_out->string());
    }
    if (options.csv_out) {
      write_csv(*options.csv_out, scene.mesh, result.displacement);
      fmt::print("wrote            {} (tag,ux,uy,uz)\n", options.csv_out->string());
    }
    return result.converged() ? kExitOk : kExitFailed;
  } catch (...) {
    return report_exception("solve");
  }
}

}  // namespace softgrasp::cli
