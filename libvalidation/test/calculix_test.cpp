// CalculiX deck writing, .frd reading and running ccx (calculix-ccx 2.20).
// The runs are small (well under a second each); they skip with a message
// when ccx is not installed.

#include "softgrasp/validation/calculix.hpp"

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "calculix_reference.hpp"
#include "softgrasp/core/error.hpp"
#include "softgrasp/fem/mesh_generators.hpp"
#include "softgrasp/fem/mesh_io.hpp"

namespace softgrasp::validation {
namespace {

namespace fs = std::filesystem;
using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::Not;

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void write_text(const fs::path& p, std::string_view text) { std::ofstream(p, std::ios::binary) << text; }

/// A 2 x 1 x 1 box of unit cells (12 tets), fixed on x = 0.
fem::TetMesh small_box() { return fem::make_box_mesh(2, 1, 1, 0.02, 0.01, 0.01); }

CalculixCase small_case(const fem::TetMesh& m) {
  CalculixCase c;
  c.material.model = fem::MaterialModel::kLinear;
  c.material.young_modulus = 1e5;
  c.material.poisson_ratio = 0.3;
  c.fixed_nodes = m.node_groups.at("xmin");
  return c;
}

// --- Deck -------------------------------------------------------------------

TEST(CalculixDeck, LinearDeckHasTheCards) {
  const fem::TetMesh m = small_box();
  CalculixCase c = small_case(m);
  const fem::Tag tip = m.node_tags[m.node_groups.at("xmax").front()];
  c.nodal_forces[tip] = Eigen::Vector3d(0.0, -1.5e-3, 0.0);
  const fs::path inp = test::calculix_job_dir("deck_linear") / "job.inp";
  write_calculix_deck(inp, m, c);
  const std::string deck = slurp(inp);
  EXPECT_THAT(deck, HasSubstr("*NODE, NSET=NALL\n"));
  EXPECT_THAT(deck, HasSubstr("*ELEMENT, TYPE=C3D4, ELSET=EALL\n"));
  EXPECT_THAT(deck, HasSubstr("*NSET, NSET=NFIXED\n"));
  EXPECT_THAT(deck, HasSubstr("*BOUNDARY\nNFIXED, 1, 3\n"));
  EXPECT_THAT(deck, HasSubstr("*ELASTIC\n1.0000000000e+05, 3.0000000000e-01\n"));
  EXPECT_THAT(deck, HasSubstr("*STEP\n*STATIC\n"));
  EXPECT_THAT(deck, Not(HasSubstr("NLGEOM")));
  EXPECT_THAT(deck, HasSubstr(fmt::format("*CLOAD\n{}, 2, -1.5000000000e-03\n", tip)));
  EXPECT_THAT(deck, HasSubstr("*NODE FILE\nU, RF\n*END STEP\n"));
  EXPECT_THAT(deck, Not(HasSubstr("*HEADING")));
  // Every field fits ccx's 20 characters.
  std::istringstream lines(deck);
  for (std::string line; std::getline(lines, line);) {
    if (line.starts_with("*")) continue;
    std::istringstream fields(line);
    for (std::string f; std::getline(fields, f, ',');) EXPECT_LE(f.size(), 20u) << line;
  }
}

TEST(CalculixDeck, NeoHookeanDeckIsNonlinearWithC10AndD1) {
  const fem::TetMesh m = small_box();
  CalculixCase c = small_case(m);
  c.material.model = fem::MaterialModel::kNeoHookean;
  c.step.nonlinear = false;  // implied by the hyperelastic law anyway
  c.step.max_increments = 50;
  const fem::Tag tip = m.node_tags[m.node_groups.at("xmax").front()];
  c.prescribed_displacements[tip] = Eigen::Vector3d(0.0, 0.0, 2e-3);
  const fs::path inp = test::calculix_job_dir("deck_neohookean") / "job.inp";
  write_calculix_deck(inp, m, c);
  const std::string deck = slurp(inp);
  // C10 = mu/2 = E / (4 (1 + nu)); D1 = 2/kappa = 6 (1 - 2 nu) / E.
  const double c10 = 1e5 / (4.0 * 1.3);
  const double d1 = 6.0 * 0.4 / 1e5;
  EXPECT_THAT(deck, HasSubstr(fmt::format("*HYPERELASTIC, NEO HOOKE\n{:.10e}, {:.10e}\n", c10, d1)));
  EXPECT_THAT(deck, HasSubstr("*STEP, NLGEOM, INC=50\n*STATIC\n1.0000000000e-01, 1.0, 1.0000000000e-05, "
                              "2.5000000000e-01\n"));
  EXPECT_THAT(
      deck, HasSubstr(fmt::format("*BOUNDARY\n{0}, 1, 1, 0.0000000000e+00\n{0}, 2, 2, 0.0000000000e+00\n{0}, "
                                  "3, 3, 2.0000000000e-03\n",
                                  tip)));
  EXPECT_THAT(deck, Not(HasSubstr("*CLOAD")));
}

TEST(CalculixDeck, RejectsInconsistentCases) {
  const fem::TetMesh m = small_box();
  const fs::path inp = test::calculix_job_dir("deck_rejects") / "job.inp";
  auto message = [&](const CalculixCase& c) -> std::string {
    try {
      write_calculix_deck(inp, m, c);
    } catch (const core::InputError& e) {
      return e.what();
    }
    return "(no error)";
  };
  CalculixCase c = small_case(m);
  c.nodal_forces[987654] = Eigen::Vector3d(1.0, 0.0, 0.0);
  EXPECT_THAT(message(c), HasSubstr("nodal_forces: node tag 987654 is not in mesh"));

  c = small_case(m);
  c.prescribed_displacements[m.node_tags[c.fixed_nodes.front()]] = Eigen::Vector3d::Zero();
  EXPECT_THAT(message(c), HasSubstr("is both fixed and prescribed"));

  c = small_case(m);
  c.fixed_nodes.clear();
  EXPECT_THAT(message(c), HasSubstr("could move rigidly"));

  c = small_case(m);
  c.fixed_nodes.push_back(m.num_nodes());
  EXPECT_THAT(message(c), HasSubstr("fixed node index 12 is out of range [0, 12)"));

  c = small_case(m);
  c.material.poisson_ratio = 0.5;
  EXPECT_THAT(message(c), HasSubstr("poisson_ratio must be in (-1, 0.5)"));

  c = small_case(m);
  c.step.initial_increment = 2.0;
  EXPECT_THAT(message(c), HasSubstr("increments must satisfy"));

  c = small_case(m);
  c.nodal_forces[m.node_tags[0]] = Eigen::Vector3d(std::nan(""), 0.0, 0.0);
  EXPECT_THAT(message(c), HasSubstr("is not finite"));
}

// --- .frd -------------------------------------------------------------------

constexpr std::string_view kFrdHeader =
    "    1C\n"
    "    1UVERSION           Version 2.20\n"
    "    2C                             3                                     1\n"
    " -1         1 0.00000E+00 0.00000E+00 0.00000E+00\n"
    " -1         2 1.00000E+00 0.00000E+00 0.00000E+00\n"
    " -1        12 0.00000E+00 1.00000E+00 0.00000E+00\n"
    " -3\n";

std::string disp_block(double time, std::string_view rows, std::string_view name = "DISP") {
  return fmt::format(
      "    1PSTEP                         1           1           1\n"
      "  100CL  101{:12.9f}           3                     0    1           1\n"
      " -4  {:<8}    4    1\n"
      " -5  D1          1    2    1    0\n"
      " -5  D2          1    2    2    0\n"
      " -5  D3          1    2    3    0\n"
      " -5  ALL         1    2    0    0    1ALL\n"
      "{} -3\n",
      time, name, rows);
}

TEST(CalculixFrd, ParsesFixedWidthRecordsThatRunTogether) {
  const fs::path frd = test::calculix_job_dir("frd_parse") / "job.frd";
  const std::string first = disp_block(0.5,
                                       " -1         1 0.00000E+00 0.00000E+00 0.00000E+00\n"
                                       " -1         2 9.99999E+00 9.99999E+00 9.99999E+00\n"
                                       " -1        12 9.99999E+00 9.99999E+00 9.99999E+00\n");
  const std::string last = disp_block(1.0,
                                      " -1         1 0.00000E+00 0.00000E+00 0.00000E+00\n"
                                      " -1         2-1.23456E-01-2.34567E-02 3.45678E-30\n"
                                      " -1        12 1.00000E-03-4.56789E+00-5.00000E-01\n");
  const std::string forces = disp_block(1.0,
                                        " -1         1-1.00000E+00 2.00000E+00-3.00000E+00\n"
                                        " -1         2 0.00000E+00 0.00000E+00 0.00000E+00\n"
                                        " -1        12 1.00000E+00-2.00000E+00 3.00000E+00\n",
                                        "FORC");
  const std::string stress =
      disp_block(1.0, " -1         1 1.00000E+00 2.00000E+00 3.00000E+00 4.00000E+00\n", "STRESS");
  write_text(frd, std::string(kFrdHeader) + first + last + forces + stress + " 9999\n");
  const CalculixResult r = read_calculix_frd(frd);
  EXPECT_EQ(r.num_displacement_blocks, 2);
  EXPECT_DOUBLE_EQ(r.step_time, 1.0);
  ASSERT_EQ(r.displacements.size(), 3u);
  EXPECT_EQ(r.displacements.at(2), Eigen::Vector3d(-1.23456e-1, -2.34567e-2, 3.45678e-30));
  EXPECT_EQ(r.displacements.at(12), Eigen::Vector3d(1e-3, -4.56789, -0.5));
  ASSERT_EQ(r.forces.size(), 3u);
  EXPECT_EQ(r.forces.at(1), Eigen::Vector3d(-1.0, 2.0, -3.0));
}

TEST(CalculixFrd, RejectsMissingTruncatedAndMalformedFiles) {
  const fs::path dir = test::calculix_job_dir("frd_rejects");
  auto message = [&](std::string_view text) -> std::string {
    write_text(dir / "bad.frd", text);
    try {
      (void)read_calculix_frd(dir / "bad.frd");
    } catch (const core::SystemError& e) {
      return e.what();
    }
    return "(no error)";
  };
  const std::string ok_rows = " -1         1 0.00000E+00 0.00000E+00 0.00000E+00\n";
  EXPECT_THAT(message(std::string(kFrdHeader) + " 9999\n"), HasSubstr("no DISP block"));
  EXPECT_THAT(message(std::string(kFrdHeader) + disp_block(1.0, ok_rows)), HasSubstr("no end record 9999"));
  const std::string open_block = disp_block(1.0, ok_rows);
  EXPECT_THAT(message(std::string(kFrdHeader) + open_block.substr(0, open_block.size() - 4)),
              HasSubstr("is not closed"));
  EXPECT_THAT(
      message(std::string(kFrdHeader) + disp_block(1.0, " -1         1 0.00000E+00 0.000\n") + " 9999\n"),
      HasSubstr("truncated nodal record"));
  EXPECT_THAT(message(std::string(kFrdHeader) +
                      disp_block(1.0, " -1         1 0.00000E+00 0.0000xE+00 0.00000E+00\n") + " 9999\n"),
              AllOf(HasSubstr("bad.frd:"), HasSubstr("bad value ' 0.0000xE+00' in columns 26-37")));
  EXPECT_THAT(message(std::string("    1C\n") + std::string("\0\1\2", 3) + "\n"), HasSubstr("binary data"));
  try {
    (void)read_calculix_frd(dir / "absent.frd");
    ADD_FAILURE() << "read a missing file";
  } catch (const core::SystemError& e) {
    EXPECT_THAT(std::string(e.what()), HasSubstr("absent.frd: cannot open"));
  }
}

// --- Running ccx --------------------------------------------------------------

TEST(CalculixRun, MissingExecutableGivesAClearError) {
  const fem::TetMesh m = small_box();
  const fs::path dir = test::calculix_job_dir("run_missing");
  write_calculix_deck(dir / "job.inp", m, small_case(m));
  CalculixRunOptions opt;
  opt.executable = "softgrasp-no-such-ccx";
  EXPECT_FALSE(calculix_available(opt));
  try {
    (void)run_calculix(dir, "job", opt);
    FAIL() << "ran a missing executable";
  } catch (const core::SystemError& e) {
    EXPECT_THAT(std::string(e.what()),
                AllOf(HasSubstr("CalculiX executable 'softgrasp-no-such-ccx' not found on PATH"),
                      HasSubstr("calculix-ccx"), HasSubstr("SOFTGRASP_CCX"), HasSubstr(dir.string())));
  }
  opt.executable = (dir / "no-ccx-here").string();
  EXPECT_THROW((void)run_calculix(dir, "job", opt), core::SystemError);
}

TEST(CalculixRun, BadJobNamesAndMissingDecks) {
  const fs::path dir = test::calculix_job_dir("run_names");
  EXPECT_THAT([&] { (void)run_calculix(dir, "job.inp"); },
              ::testing::ThrowsMessage<core::SystemError>(HasSubstr("without directory or '.inp'")));
  EXPECT_THAT([&] { (void)run_calculix(dir, "nothing"); },
              ::testing::ThrowsMessage<core::SystemError>(HasSubstr("nothing.inp does not exist")));
}

TEST(CalculixRun, FailingExecutableReportsItsOutput) {
  // `false` stands in for a ccx that fails: exit status 1, no output.
  const fem::TetMesh m = small_box();
  const fs::path dir = test::calculix_job_dir("run_false");
  write_calculix_deck(dir / "job.inp", m, small_case(m));
  CalculixRunOptions opt;
  opt.executable = "false";
  if (!calculix_available(opt)) GTEST_SKIP() << "no 'false' on PATH";
  EXPECT_THAT([&] { (void)run_calculix(dir, "job", opt); },
              ::testing::ThrowsMessage<core::SystemError>(AllOf(
                  HasSubstr("'false -i job'"), HasSubstr("exited with status 1"), HasSubstr("(no output)"))));
}

TEST(CalculixRun, CcxErrorsAreReported) {
  SOFTGRASP_REQUIRE_CALCULIX();
  // A deck whose *BOUNDARY names a node set that does not exist: ccx prints
  // "*ERROR reading *BOUNDARY: node set NOPE" and exits with status 201.
  const fem::TetMesh m = small_box();
  const fs::path dir = test::calculix_job_dir("run_ccx_error");
  write_calculix_deck(dir / "job.inp", m, small_case(m));
  std::string deck = slurp(dir / "job.inp");
  const std::size_t at = deck.find("NFIXED, 1, 3");
  ASSERT_NE(at, std::string::npos);
  deck.replace(at, 6, "NOPE");
  write_text(dir / "job.inp", deck);
  try {
    (void)run_calculix(dir, "job");
    FAIL() << "ccx accepted a broken deck";
  } catch (const core::SystemError& e) {
    EXPECT_THAT(std::string(e.what()),
                AllOf(HasSubstr("'ccx -i job' in " + dir.string()), HasSubstr("exited with status"),
                      HasSubstr("last lines of"), HasSubstr("node set NOPE")));
  }
}

// --- Solves -----------------------------------------------------------------

struct TipResult {
  double uy = 0.0;                                     // mean tip deflection (m)
  double ux = 0.0;                                     // mean axial tip displacement (m)
  Eigen::Vector3d reaction = Eigen::Vector3d::Zero();  // sum of RF at fixed nodes (N)
  CalculixSolution solution;
};

TipResult solve_beam(const test::ReferenceCase& rc, const std::string& job_dir) {
  TipResult t;
  t.solution = solve_with_calculix(test::calculix_job_dir(job_dir), "beam", rc.scene.mesh, rc.ccx);
  for (fem::Index i : rc.loaded_nodes) {
    t.uy += t.solution.displacement(1, i) / static_cast<double>(rc.loaded_nodes.size());
    t.ux += t.solution.displacement(0, i) / static_cast<double>(rc.loaded_nodes.size());
  }
  for (fem::Index i : rc.ccx.fixed_nodes) t.reaction += t.solution.nodal_force.col(i);
  return t;
}

TEST(CalculixBeam, LinearTipLoadConvergesToBeamTheory) {
  SOFTGRASP_REQUIRE_CALCULIX();
  // Euler-Bernoulli: delta = P L^3 / (3 E I); shear (Timoshenko, kappa = 5/6)
  // adds 3 E I / (kappa G A L^2) = 0.8 % for L/h = 10.
  const double E = 1e5, nu = 0.3, L = 0.1, b = 0.01, h = 0.01, P = 2.5e-5;
  const double I = b * h * h * h / 12.0;
  const double delta_eb = P * L * L * L / (3.0 * E * I);
  const double shear = 3.0 * E * I / (5.0 / 6.0 * E / (2.0 * (1.0 + nu)) * b * h * L * L);
  const double delta = delta_eb * (1.0 + shear);

  double ratio[3] = {};
  const char* scenes[3] = {"beam_coarse", "beam", "beam_fine"};
  for (int k = 0; k < 3; ++k) {
    // The scene's mesh is beam.msh; the refinements are loaded through a
    // scene written beside them.
    const fs::path yaml = test::calculix_job_dir(std::string("beam_scene_") + scenes[k]) / "beam.yaml";
    write_text(
        yaml,
        fmt::format("mesh: {}\nmaterial: {{model: linear, young_modulus: 1e5, poisson_ratio: 0.3}}\n"
                    "fixed: {{physical_group: fixed_end}}\ncandidates: {{auto: 4}}\nfeatures: {{auto: 8}}\n",
                    test::scene_file(std::string(scenes[k]) + ".msh").string()));
    test::ReferenceCase rc =
        test::beam_tip_load_case(fem::MaterialModel::kLinear, Eigen::Vector3d(0.0, -P, 0.0), yaml.string());
    const TipResult t = solve_beam(rc, std::string("beam_linear_") + scenes[k]);
    ratio[k] = -t.uy / delta;
    RecordProperty(std::string("tip_ratio_") + scenes[k], fmt::format("{:.4f}", ratio[k]));
    // Direction: the tip moves along the load, and barely along the axis.
    EXPECT_LT(t.uy, 0.0) << scenes[k];
    EXPECT_LT(std::abs(t.ux), 1e-3 * std::abs(t.uy)) << scenes[k];
    // Equilibrium: the clamp reacts with -P.
    EXPECT_NEAR(t.reaction.y(), P, 1e-4 * P) << scenes[k];
    EXPECT_NEAR(t.reaction.x(), 0.0, 1e-4 * P) << scenes[k];
    EXPECT_EQ(t.solution.run.output.find("*ERROR"), std::string::npos);
  }
  std::printf("C3D4 cantilever tip / Timoshenko: 20x2x2 %.3f, 40x4x4 %.3f, 60x6x6 %.3f\n", ratio[0], ratio[1],
              ratio[2]);
  // C3D4 is stiff in bending: short of beam theory, converging from below.
  EXPECT_LT(ratio[0], ratio[1]);
  EXPECT_LT(ratio[1], ratio[2]);
  EXPECT_LT(ratio[2], 1.0);
  EXPECT_GT(ratio[1], 0.75) << "40x4x4: measured 0.79";
  EXPECT_GT(ratio[2], 0.85) << "60x6x6 within 15 % (measured 0.89)";
  // Error ~ h^p with p between 1 and 2.
  const double p = std::log((1.0 - ratio[1]) / (1.0 - ratio[2])) / std::log(1.5);
  EXPECT_GT(p, 1.0);
  EXPECT_LT(p, 2.5);
}

TEST(CalculixBeam, NeoHookeanLargeDeflectionConverges) {
  SOFTGRASP_REQUIRE_CALCULIX();
  const double P = 5e-3;  // linear theory: 20 mm = 0.2 L
  const test::ReferenceCase nl =
      test::beam_tip_load_case(fem::MaterialModel::kNeoHookean, Eigen::Vector3d(0.0, -P, 0.0));
  const TipResult t = solve_beam(nl, "beam_neohookean");
  EXPECT_DOUBLE_EQ(t.solution.frd.step_time, 1.0);
  EXPECT_GT(t.solution.frd.num_displacement_blocks, 1) << "NLGEOM in increments";
  EXPECT_LT(t.uy, -0.1 * 0.1) << "a large deflection (> 0.1 L)";
  // Large rotation shortens the projection on the axis: u_x ~ -(3/5) uy^2 / L
  // for a cantilever tip (inextensible elastica, first order).
  EXPECT_LT(t.ux, 0.0);
  EXPECT_NEAR(t.ux, -0.6 * t.uy * t.uy / 0.1, 0.15 * 0.6 * t.uy * t.uy / 0.1);
  // The clamp balances the load (the load keeps its direction under NLGEOM).
  EXPECT_NEAR(t.reaction.y(), P, 1e-3 * P);

  // Against the linear solve of the same mesh: the same order, and smaller
  // (the follower-free load loses lever arm as the beam bends).
  const test::ReferenceCase lin =
      test::beam_tip_load_case(fem::MaterialModel::kLinear, Eigen::Vector3d(0.0, -P, 0.0));
  const TipResult tl = solve_beam(lin, "beam_neohookean_linear");
  EXPECT_LT(std::abs(t.uy), std::abs(tl.uy));
  EXPECT_GT(std::abs(t.uy), 0.9 * std::abs(tl.uy));
}

TEST(CalculixBeam, NeoHookeanAtSmallStrainIsLinearElasticity) {
  SOFTGRASP_REQUIRE_CALCULIX();
  // Checks the deck's constants: with C10 = mu/2 and D1 = 2/kappa the
  // Neo-Hookean law linearises to the same E, nu. A wrong factor would show
  // here as a different stiffness.
  const Eigen::Vector3d tiny(0.0, -2.5e-8, 0.0);  // tip ~1e-7 m = 1e-6 L
  const test::ReferenceCase nh = test::beam_tip_load_case(fem::MaterialModel::kNeoHookean, tiny, "beam.yaml");
  const test::ReferenceCase lin = test::beam_tip_load_case(fem::MaterialModel::kLinear, tiny, "beam.yaml");
  const CalculixSolution a =
      solve_with_calculix(test::calculix_job_dir("beam_small_nh"), "beam", nh.scene.mesh, nh.ccx);
  const CalculixSolution b =
      solve_with_calculix(test::calculix_job_dir("beam_small_lin"), "beam", lin.scene.mesh, lin.ccx);
  EXPECT_LT(relative_max_difference(a.displacement, b.displacement), 1e-4);
}

TEST(CalculixLiver, PaperSection51LinearCaseRuns) {
  SOFTGRASP_REQUIRE_CALCULIX();
  const test::ReferenceCase rc = test::paper_s51_case();
  ASSERT_EQ(rc.ccx.nodal_forces.size(), 1u);
  const CalculixSolution s =
      solve_with_calculix(test::calculix_job_dir(rc.name), "job", rc.scene.mesh, rc.ccx);
  const fem::Index node = rc.loaded_nodes.front();
  // Linear elastic, E = 1000 MPa: micrometres, pushed along the load (-z).
  const Eigen::Vector3d u = s.displacement.col(node);
  EXPECT_LT(u.z(), 0.0);
  EXPECT_LT(u.norm(), 1e-3);
  EXPECT_GT(u.norm(), 1e-7);
  Eigen::Index argmax = 0;
  (void)s.displacement.colwise().norm().maxCoeff(&argmax);
  EXPECT_EQ(argmax, node) << "a point load moves its own node most";
  for (fem::Index i : rc.scene.fixed_nodes) EXPECT_EQ(s.displacement.col(i).norm(), 0.0);
  Eigen::Vector3d reaction = Eigen::Vector3d::Zero();
  for (fem::Index i : rc.scene.fixed_nodes) reaction += s.nodal_force.col(i);
  EXPECT_NEAR(reaction.z(), 100.0, 1e-3 * 100.0);
  // Linearity of the reference itself: half the load, half the displacement
  // (to the .frd's 6 digits).
  test::ReferenceCase half = rc;
  half.ccx.nodal_forces.begin()->second *= 0.5;
  const CalculixSolution s2 =
      solve_with_calculix(test::calculix_job_dir("paper_s51_half"), "job", rc.scene.mesh, half.ccx);
  EXPECT_LT(relative_max_difference(2.0 * s2.displacement, s.displacement), 1e-5);
}

TEST(CalculixLiver, NeoHookeanPullAndLiftConverge) {
  SOFTGRASP_REQUIRE_CALCULIX();
  {
    const test::ReferenceCase rc = test::liver_pull_case();
    ASSERT_GE(rc.loaded_nodes.size(), 3u);
    const CalculixSolution s =
        solve_with_calculix(test::calculix_job_dir(rc.name), "job", rc.scene.mesh, rc.ccx);
    double uz = 0.0;
    for (fem::Index i : rc.loaded_nodes)
      uz += s.displacement(2, i) / static_cast<double>(rc.loaded_nodes.size());
    std::printf("liver pull: %zu nodes, mean lift %.2f mm, largest %.2f mm, %d increments, %.2f s\n",
                rc.loaded_nodes.size(), 1e3 * uz, 1e3 * s.displacement.colwise().norm().maxCoeff(),
                s.frd.num_displacement_blocks, s.run.wall_seconds);
    EXPECT_GT(uz, 0.01) << "large deformation: more than 10 mm";
    Eigen::Vector3d reaction = Eigen::Vector3d::Zero();
    for (fem::Index i : rc.scene.fixed_nodes) reaction += s.nodal_force.col(i);
    EXPECT_NEAR(reaction.z(),
                -rc.ccx.nodal_forces.begin()->second.z() * static_cast<double>(rc.loaded_nodes.size()), 1e-3);
  }
  {
    const test::ReferenceCase rc = test::liver_lift_case();
    const CalculixSolution s =
        solve_with_calculix(test::calculix_job_dir(rc.name), "job", rc.scene.mesh, rc.ccx);
    for (fem::Index i : rc.loaded_nodes) {
      EXPECT_LT((s.displacement.col(i) - Eigen::Vector3d(0.0, 0.0, 0.03)).norm(), 1e-6) << "prescribed node";
    }
    std::printf("liver lift: %zu nodes by 30 mm, %d increments, %.2f s\n", rc.loaded_nodes.size(),
                s.frd.num_displacement_blocks, s.run.wall_seconds);
  }
}

TEST(CalculixTags, ResultsAreKeyedByTheMeshsOwnTags) {
  SOFTGRASP_REQUIRE_CALCULIX();
  // Same box twice: tags 1..n, and sparse tags 10 i + 7.
  fem::TetMesh dense = fem::make_box_mesh(4, 1, 1, 0.04, 0.01, 0.01);
  fem::TetMesh sparse = dense;
  for (fem::Tag& t : sparse.node_tags) t = 10 * t + 7;
  fem::build_node_lookup(sparse);
  auto solve = [](const fem::TetMesh& m, const std::string& name) {
    CalculixCase c = small_case(m);
    for (fem::Index i : m.node_groups.at("xmax"))
      c.nodal_forces[m.node_tags[i]] = Eigen::Vector3d(0.0, 0.0, -1e-4);
    return solve_with_calculix(test::calculix_job_dir(name), "job", m, c);
  };
  const CalculixSolution a = solve(dense, "tags_dense");
  const CalculixSolution b = solve(sparse, "tags_sparse");
  EXPECT_EQ(b.frd.displacements.begin()->first, 17);
  EXPECT_LT(relative_max_difference(b.displacement, a.displacement), 1e-5);
  EXPECT_LT(a.displacement.row(2).minCoeff(), 0.0);
}

TEST(CalculixHelpers, RelativeMaxDifferenceAndNodeMatrix) {
  const fem::TetMesh m = small_box();
  Eigen::Matrix3Xd ref = Eigen::Matrix3Xd::Zero(3, m.num_nodes());
  ref(2, 5) = -2.0;
  Eigen::Matrix3Xd u = ref;
  u(0, 3) = 1e-4;
  EXPECT_DOUBLE_EQ(relative_max_difference(u, ref), 0.5e-4);
  std::map<fem::Tag, Eigen::Vector3d> by_tag{{m.node_tags[5], Eigen::Vector3d(0.0, 0.0, -2.0)}};
  EXPECT_EQ(to_node_matrix(m, by_tag), ref);
  EXPECT_THROW((void)to_node_matrix(m, by_tag, /*require_all=*/true), core::SystemError);
  by_tag[424242] = Eigen::Vector3d::Zero();
  EXPECT_THROW((void)to_node_matrix(m, by_tag), core::InputError);
}

}  // namespace
}  // namespace softgrasp::validation
