#include "softgrasp/validation/calculix.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <signal.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <set>
#include <thread>

#include "softgrasp/core/error.hpp"
#include "softgrasp/core/line_scanner.hpp"
#include "softgrasp/core/text.hpp"

namespace softgrasp::validation {
namespace {

namespace fs = std::filesystem;

constexpr fem::Tag kMaxCalculixNumber = 99'999'999;
// A result file holds a few blocks of one line per node: 1 GiB is ~10^7
// nodes, far beyond any mesh the FE model is solved on (meshes are at most
// fem::kMaxMeshFileBytes). The log is only shown on failure.
constexpr std::size_t kMaxFrdBytes = 1024 * core::kMiB;
constexpr std::size_t kMaxLogBytes = 16 * core::kMiB;

/// A number as a deck field: %.10e is at most 17 characters, within ccx's 20.
std::string num(double v) { return fmt::format("{:.10e}", v); }

void check_finite(const Eigen::Vector3d& v, std::string_view what, fem::Tag tag) {
  if (!v.allFinite()) {
    throw core::InputError(fmt::format("CalculiX deck: {} at node {} is not finite ({}, {}, {})", what, tag,
                                       v.x(), v.y(), v.z()));
  }
}

fem::Index index_of_tag(const fem::TetMesh& mesh, fem::Tag tag, std::string_view what) {
  const std::optional<fem::Index> i = mesh.node_index(tag);
  if (!i)
    throw core::InputError(
        fmt::format("CalculiX deck: {}: node tag {} is not in mesh {}", what, tag, mesh.source));
  return *i;
}

void check_material(const fem::MaterialParams& m) {
  if (!(m.young_modulus > 0.0) || !std::isfinite(m.young_modulus)) {
    throw core::InputError(
        fmt::format("CalculiX deck: young_modulus must be > 0 Pa, got {}", m.young_modulus));
  }
  if (!(m.poisson_ratio > -1.0 && m.poisson_ratio < 0.5)) {
    throw core::InputError(
        fmt::format("CalculiX deck: poisson_ratio must be in (-1, 0.5), got {}", m.poisson_ratio));
  }
  if (!(m.density > 0.0) || !std::isfinite(m.density)) {
    throw core::InputError(fmt::format("CalculiX deck: density must be > 0 kg/m^3, got {}", m.density));
  }
}

void check_step(const CalculixStep& s) {
  if (!(s.min_increment > 0.0 && s.min_increment <= s.initial_increment &&
        s.initial_increment <= s.max_increment && s.max_increment <= 1.0)) {
    throw core::InputError(
        fmt::format("CalculiX deck: increments must satisfy 0 < min ({}) <= initial ({}) <= max ({}) <= 1 "
                    "(fractions of the step)",
                    s.min_increment, s.initial_increment, s.max_increment));
  }
  if (s.max_increments < 1) {
    throw core::InputError(
        fmt::format("CalculiX deck: max_increments must be >= 1, got {}", s.max_increments));
  }
}

/// The last `count` non-empty lines of `text`, indented, for error messages.
std::string tail_lines(const std::string& text, int count) {
  std::vector<std::string_view> lines;
  core::LineScanner s(text, "");
  while (s.next()) lines.push_back(s.line());
  const std::size_t first = lines.size() > static_cast<std::size_t>(count) ? lines.size() - count : 0;
  std::string out;
  for (std::size_t i = first; i < lines.size(); ++i) out += "    | " + std::string(lines[i]) + "\n";
  if (out.empty()) out = "    | (no output)\n";
  return out;
}

bool is_executable_file(const fs::path& p) {
  struct stat st {};
  return ::stat(p.c_str(), &st) == 0 && S_ISREG(st.st_mode) && ::access(p.c_str(), X_OK) == 0;
}

bool has_env_prefix(const char* entry, std::string_view name) {
  return std::strncmp(entry, name.data(), name.size()) == 0 && entry[name.size()] == '=';
}

/// Parses one fixed-width frd value field (E12.5). Returns false if it is not
/// a finite number.
bool parse_field(std::string_view field, double& out) {
  const auto value = core::parse_real(core::trim(field));
  if (!value || !std::isfinite(*value)) return false;
  out = *value;
  return true;
}

}  // namespace

// ---------------------------------------------------------------------------
// Deck

void write_calculix_deck(const fs::path& inp_path, const fem::TetMesh& mesh, const CalculixCase& c) {
  check_material(c.material);
  check_step(c.step);
  const fem::Index n = mesh.num_nodes();
  if (n == 0 || mesh.num_tets() == 0) throw core::InputError("CalculiX deck: the mesh has no tetrahedra");
  if (static_cast<fem::Index>(mesh.node_tags.size()) != n) {
    throw core::InputError(fmt::format("CalculiX deck: mesh {} has {} node tags for {} nodes", mesh.source,
                                       mesh.node_tags.size(), n));
  }
  for (fem::Tag t : mesh.node_tags) {
    if (t < 1 || t > kMaxCalculixNumber) {
      throw core::InputError(
          fmt::format("CalculiX deck: node tag {} of mesh {} is outside ccx's node numbers [1, {}]; "
                      "renumber the mesh",
                      t, mesh.source, kMaxCalculixNumber));
    }
  }

  std::set<fem::Index> fixed;
  for (fem::Index i : c.fixed_nodes) {
    if (i < 0 || i >= n) {
      throw core::InputError(
          fmt::format("CalculiX deck: fixed node index {} is out of range [0, {}) (fixed_nodes are "
                      "internal indices, as fem::Scene::fixed_nodes)",
                      i, n));
    }
    fixed.insert(i);
  }
  for (const auto& [tag, u] : c.prescribed_displacements) {
    const fem::Index i = index_of_tag(mesh, tag, "prescribed_displacements");
    check_finite(u, "prescribed displacement", tag);
    if (fixed.contains(i)) {
      throw core::InputError(fmt::format("CalculiX deck: node {} is both fixed and prescribed", tag));
    }
  }
  for (const auto& [tag, f] : c.nodal_forces) {
    index_of_tag(mesh, tag, "nodal_forces");
    check_finite(f, "nodal force", tag);
  }
  if (fixed.empty() && c.prescribed_displacements.empty()) {
    throw core::InputError("CalculiX deck: no fixed and no prescribed node; the body could move rigidly");
  }

  const fem::MaterialParams& m = c.material;
  const bool hyperelastic = m.model == fem::MaterialModel::kNeoHookean;
  const bool nonlinear = c.step.nonlinear || hyperelastic;

  std::string out;
  out.reserve(static_cast<std::size_t>(n) * 64 + mesh.tets.size() * 48 + 1024);
  out += "** softgrasp CalculiX deck (libfem/src/calculix.cpp)\n";
  out += fmt::format("** mesh: {} ({} nodes, {} C3D4)\n", mesh.source, n, mesh.num_tets());
  out += fmt::format("** material: {}, E = {} Pa, nu = {}\n", to_string(m.model), m.young_modulus,
                     m.poisson_ratio);
  out += "*NODE, NSET=NALL\n";
  for (fem::Index i = 0; i < n; ++i) {
    out += fmt::format("{}, {}, {}, {}\n", mesh.node_tags[i], num(mesh.nodes(0, i)), num(mesh.nodes(1, i)),
                       num(mesh.nodes(2, i)));
  }
  out += "*ELEMENT, TYPE=C3D4, ELSET=EALL\n";
  for (std::size_t e = 0; e < mesh.tets.size(); ++e) {
    const auto& t = mesh.tets[e];
    out += fmt::format("{}, {}, {}, {}, {}\n", e + 1, mesh.node_tags[t[0]], mesh.node_tags[t[1]],
                       mesh.node_tags[t[2]], mesh.node_tags[t[3]]);
  }
  if (!fixed.empty()) {
    out += "*NSET, NSET=NFIXED\n";
    for (fem::Index i : fixed) out += fmt::format("{},\n", mesh.node_tags[i]);
  }
  out += "*MATERIAL, NAME=TISSUE\n";
  if (hyperelastic) {
    // ccx/Abaqus compressible Neo-Hooke: W = C10 (I1bar - 3) + (J - 1)^2 / D1.
    out += "*HYPERELASTIC, NEO HOOKE\n";
    out += fmt::format("{}, {}\n", num(m.shear_modulus() / 2.0), num(2.0 / m.bulk_modulus()));
  } else {
    out += "*ELASTIC\n";
    out += fmt::format("{}, {}\n", num(m.young_modulus), num(m.poisson_ratio));
  }
  out += fmt::format("*DENSITY\n{}\n", num(m.density));
  out += "*SOLID SECTION, ELSET=EALL, MATERIAL=TISSUE\n";
  if (!fixed.empty()) out += "*BOUNDARY\nNFIXED, 1, 3\n";

  if (nonlinear) {
    out += fmt::format("*STEP, NLGEOM, INC={}\n", c.step.max_increments);
    out += c.step.fixed_increments ? "*STATIC, DIRECT\n" : "*STATIC\n";
    out += fmt::format("{}, 1.0, {}, {}\n", num(c.step.initial_increment), num(c.step.min_increment),
                       num(c.step.max_increment));
  } else {
    out += "*STEP\n*STATIC\n";
  }
  if (!c.prescribed_displacements.empty()) {
    out += "*BOUNDARY\n";
    for (const auto& [tag, u] : c.prescribed_displacements) {
      for (int d = 0; d < 3; ++d) out += fmt::format("{}, {}, {}, {}\n", tag, d + 1, d + 1, num(u[d]));
    }
  }
  bool any_force = false;
  for (const auto& [tag, f] : c.nodal_forces) any_force = any_force || !f.isZero(0.0);
  if (any_force) {
    out += "*CLOAD\n";
    for (const auto& [tag, f] : c.nodal_forces) {
      for (int d = 0; d < 3; ++d) {
        if (f[d] != 0.0) out += fmt::format("{}, {}, {}\n", tag, d + 1, num(f[d]));
      }
    }
  }
  out += "*NODE FILE\nU, RF\n*END STEP\n";

  std::ofstream file(inp_path, std::ios::binary | std::ios::trunc);
  if (!file)
    throw core::SystemError(
        fmt::format("{}: cannot open for writing: {}", inp_path.string(), std::strerror(errno)));
  file << out;
  file.close();
  if (!file) throw core::SystemError(fmt::format("{}: write failed", inp_path.string()));
}

// ---------------------------------------------------------------------------
// Results

CalculixResult read_calculix_frd(const fs::path& frd_path) {
  // A result file that cannot be read or parsed means ccx failed, not that
  // the user's input is wrong: core::SystemError throughout.
  const auto text = core::try_read_file(frd_path, "CalculiX result file", kMaxFrdBytes);
  if (!text) throw core::SystemError(text.error());
  const std::string where = frd_path.string();
  core::LineScanner s(*text, where);

  CalculixResult result;
  enum class Block { kNone, kDisp, kForc, kOther };
  Block block = Block::kNone;
  std::int64_t block_line = 0;
  std::map<fem::Tag, Eigen::Vector3d> current;
  double pending_time = 0.0;
  double current_time = 0.0;
  bool ended = false;

  while (s.next()) {
    const std::string_view line = s.line();
    if (line.find('\0') != std::string_view::npos) {
      throw core::SystemError(fmt::format(
          "{}: binary data; only ASCII .frd files are read (the default of *NODE FILE)", s.where()));
    }
    if (line.size() < 3) continue;
    const std::string_view key(line.data(), 3);
    if (line.starts_with("  100C")) {
      // "  100CL  101 1.000000000 ...": the step time is the field after the
      // record id and the result-set number.
      if (line.size() < 24 || !parse_field(line.substr(12, 12), pending_time)) {
        throw core::SystemError(
            fmt::format("{}: malformed result header (expected the step time in columns 13-24): "
                        "'{}'",
                        s.where(), line));
      }
    } else if (key == " -4") {
      if (block != Block::kNone) {
        throw core::SystemError(fmt::format("{}: a result block starts before the block of line {} ended",
                                            s.where(), block_line));
      }
      const std::string_view name =
          line.size() > 5 ? core::trim(line.substr(5, std::min<std::size_t>(8, line.size() - 5))) : "";
      block = name == "DISP" ? Block::kDisp : name == "FORC" ? Block::kForc : Block::kOther;
      block_line = s.line_number();
      current_time = pending_time;
      current.clear();
    } else if (key == " -1" && (block == Block::kDisp || block == Block::kForc)) {
      // " -1" + node (I10) + 3 x E12.5; the value fields may run together.
      if (line.size() < 13 + 3 * 12) {
        throw core::SystemError(fmt::format(
            "{}: truncated nodal record (expected ' -1', node I10, 3 x E12.5): '{}'", s.where(), line));
      }
      const std::string_view node_field = core::trim(line.substr(3, 10));
      const std::optional<std::int64_t> parsed = core::parse_integer(node_field);
      const fem::Tag node = parsed.value_or(0);
      if (!parsed || node < 1) {
        throw core::SystemError(
            fmt::format("{}: bad node number '{}' in columns 4-13", s.where(), node_field));
      }
      Eigen::Vector3d v;
      for (int k = 0; k < 3; ++k) {
        if (!parse_field(line.substr(13 + 12 * static_cast<std::size_t>(k), 12), v[k])) {
          throw core::SystemError(
              fmt::format("{}: bad value '{}' in columns {}-{} (expected E12.5)", s.where(),
                          line.substr(13 + 12 * static_cast<std::size_t>(k), 12), 14 + 12 * k, 25 + 12 * k));
        }
      }
      if (!current.emplace(node, v).second) {
        throw core::SystemError(fmt::format("{}: node {} appears twice in one block", s.where(), node));
      }
    } else if (key == " -3") {
      if (block == Block::kDisp) {
        result.displacements = std::move(current);
        result.step_time = current_time;
        ++result.num_displacement_blocks;
      } else if (block == Block::kForc) {
        result.forces = std::move(current);
      }
      current.clear();
      block = Block::kNone;
    } else if (core::trim(line) == "9999") {
      ended = true;
      break;
    }
  }
  if (block != Block::kNone) {
    throw core::SystemError(
        fmt::format("{}: truncated: the result block of line {} is not closed", where, block_line));
  }
  if (result.num_displacement_blocks == 0) {
    throw core::SystemError(
        fmt::format("{}: no DISP block (was *NODE FILE U requested, and did the step finish?)", where));
  }
  if (!ended) throw core::SystemError(fmt::format("{}: truncated: no end record 9999", where));
  return result;
}

// ---------------------------------------------------------------------------
// Running ccx

std::string default_calculix_executable() {
  const char* env = std::getenv("SOFTGRASP_CCX");
  return env != nullptr && *env != '\0' ? std::string(env) : std::string("ccx");
}

bool calculix_available(const CalculixRunOptions& options) {
  const std::string& exe = options.executable;
  if (exe.empty()) return false;
  if (exe.find('/') != std::string::npos) return is_executable_file(exe);
  const char* path_env = std::getenv("PATH");
  const std::string path = path_env != nullptr ? path_env : "/usr/bin:/bin";
  std::size_t start = 0;
  while (start <= path.size()) {
    const std::size_t end = std::min(path.find(':', start), path.size());
    const std::string dir = path.substr(start, end - start);
    if (is_executable_file(fs::path(dir.empty() ? "." : dir) / exe)) return true;
    start = end + 1;
  }
  return false;
}

CalculixRun run_calculix(const fs::path& job_dir, std::string_view job, const CalculixRunOptions& options) {
  const std::string job_name(job);
  if (job_name.empty() || job_name.find('/') != std::string::npos || job_name.ends_with(".inp")) {
    throw core::SystemError(
        fmt::format("CalculiX job name '{}' must be a plain name without directory or '.inp'", job_name));
  }
  std::error_code ec;
  const fs::path dir = fs::absolute(job_dir, ec);
  CalculixRun run;
  run.inp = dir / (job_name + ".inp");
  run.frd = dir / (job_name + ".frd");
  const fs::path log = dir / (job_name + ".log");
  if (!fs::is_regular_file(run.inp)) {
    throw core::SystemError(fmt::format("CalculiX: input deck {} does not exist", run.inp.string()));
  }
  fs::remove(run.frd, ec);

  std::string exe = options.executable;
  if (exe.find('/') != std::string::npos) exe = fs::absolute(exe, ec).string();  // ccx runs in job_dir
  const std::string command = fmt::format("{} -i {}", options.executable, job_name);

  // Environment: ours, with the thread counts replaced.
  const int threads = std::max(1, options.threads);
  std::vector<std::string> env_strings;
  constexpr std::string_view kThreadVars[] = {"OMP_NUM_THREADS", "CCX_NPROC_STIFFNESS",
                                              "CCX_NPROC_EQUATION_SOLVER", "CCX_NPROC_RESULTS",
                                              "NUMBER_OF_CPUS"};
  for (char** e = environ; e != nullptr && *e != nullptr; ++e) {
    bool replaced = false;
    for (std::string_view v : kThreadVars) replaced = replaced || has_env_prefix(*e, v);
    if (!replaced) env_strings.emplace_back(*e);
  }
  for (std::string_view v : kThreadVars) env_strings.push_back(fmt::format("{}={}", v, threads));
  std::vector<char*> envp;
  for (std::string& s : env_strings) envp.push_back(s.data());
  envp.push_back(nullptr);

  std::string arg_i = "-i";
  std::string arg_job = job_name;
  std::vector<char*> argv = {exe.data(), arg_i.data(), arg_job.data(), nullptr};

  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addchdir_np(&actions, dir.c_str());
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);

  const auto t0 = std::chrono::steady_clock::now();
  pid_t pid = -1;
  const int spawn_rc = ::posix_spawnp(&pid, exe.c_str(), &actions, nullptr, argv.data(), envp.data());
  posix_spawn_file_actions_destroy(&actions);
  if (spawn_rc != 0) {
    if (spawn_rc == ENOENT) {
      throw core::SystemError(
          fmt::format("CalculiX executable '{}' not found{} (install calculix-ccx, or set "
                      "SOFTGRASP_CCX to its path); could not run '{}' in {}",
                      options.executable, options.executable.find('/') == std::string::npos ? " on PATH" : "",
                      command, dir.string()));
    }
    throw core::SystemError(fmt::format("CalculiX: could not start '{}' in {}: {}", command, dir.string(),
                                        std::strerror(spawn_rc)));
  }

  int status = 0;
  bool timed_out = false;
  while (true) {
    const pid_t r = ::waitpid(pid, &status, WNOHANG);
    if (r == pid) break;
    if (r < 0 && errno != EINTR) {
      throw core::SystemError(
          fmt::format("CalculiX: waitpid for '{}' failed: {}", command, std::strerror(errno)));
    }
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (elapsed > options.timeout_seconds) {
      ::kill(pid, SIGKILL);
      while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
      }
      timed_out = true;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  run.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  run.output = core::try_read_file(log, "CalculiX log", kMaxLogBytes).value_or("");

  std::string failure;
  if (timed_out) {
    failure = fmt::format("timed out after {} s and was killed", options.timeout_seconds);
  } else if (WIFSIGNALED(status)) {
    failure = fmt::format("was killed by signal {} ({})", WTERMSIG(status), strsignal(WTERMSIG(status)));
  } else if (WIFEXITED(status) && WEXITSTATUS(status) != 0) {
    failure = fmt::format("exited with status {}", WEXITSTATUS(status));
  } else if (run.output.find("*ERROR") != std::string::npos) {
    failure = "reported *ERROR";
  } else if (!fs::is_regular_file(run.frd)) {
    failure = fmt::format("wrote no {}", run.frd.filename().string());
  }
  if (!failure.empty()) {
    throw core::SystemError(fmt::format("CalculiX: '{}' in {} {}; last lines of {}:\n{}", command,
                                        dir.string(), failure, log.string(), tail_lines(run.output, 15)));
  }
  return run;
}

// ---------------------------------------------------------------------------
// Convenience

Eigen::Matrix3Xd to_node_matrix(const fem::TetMesh& mesh, const std::map<fem::Tag, Eigen::Vector3d>& by_tag,
                                bool require_all) {
  Eigen::Matrix3Xd m = Eigen::Matrix3Xd::Zero(3, mesh.num_nodes());
  std::vector<bool> seen(static_cast<std::size_t>(mesh.num_nodes()), false);
  for (const auto& [tag, v] : by_tag) {
    const fem::Index i = index_of_tag(mesh, tag, "result");
    m.col(i) = v;
    seen[static_cast<std::size_t>(i)] = true;
  }
  if (require_all) {
    for (fem::Index i = 0; i < mesh.num_nodes(); ++i) {
      if (!seen[static_cast<std::size_t>(i)]) {
        throw core::SystemError(fmt::format("CalculiX results have no value for node {} of mesh {}",
                                            mesh.node_tags[i], mesh.source));
      }
    }
  }
  return m;
}

CalculixSolution solve_with_calculix(const fs::path& job_dir, std::string_view job, const fem::TetMesh& mesh,
                                     const CalculixCase& load_case, const CalculixRunOptions& options) {
  fs::create_directories(job_dir);
  const fs::path inp = job_dir / (std::string(job) + ".inp");
  write_calculix_deck(inp, mesh, load_case);
  CalculixSolution s;
  s.run = run_calculix(job_dir, job, options);
  s.frd = read_calculix_frd(s.run.frd);
  if (std::abs(s.frd.step_time - 1.0) > 1e-6) {
    throw core::SystemError(
        fmt::format("CalculiX: {}: the step did not complete (last results at step time {})",
                    s.run.frd.string(), s.frd.step_time));
  }
  s.displacement = to_node_matrix(mesh, s.frd.displacements, /*require_all=*/true);
  s.nodal_force = to_node_matrix(mesh, s.frd.forces, /*require_all=*/false);
  return s;
}

double relative_max_difference(const Eigen::Matrix3Xd& u, const Eigen::Matrix3Xd& reference) {
  SOFTGRASP_INVARIANT(u.cols() == reference.cols());
  if (u.cols() == 0) return 0.0;
  const double diff = (u - reference).colwise().norm().maxCoeff();
  const double scale = reference.colwise().norm().maxCoeff();
  return scale > 0.0 ? diff / scale : diff;
}

}  // namespace softgrasp::validation
