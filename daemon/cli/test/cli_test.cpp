// The `softgrasp` command line as a user runs it: the built binary on the shipped liver scene and target.
// plan --json names the grasp node and ranks every candidate; simulate --json reports a decreasing error; a
// bad target is a non-zero exit naming the file; bench planner writes its CSV with the documented header.

#include <gtest/gtest.h>
#include <stdlib.h>
#include <sys/wait.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "softgrasp/fem/scene.hpp"
#include "softgrasp/validation/bench_protocol.hpp"

namespace {

namespace fs = std::filesystem;

const fs::path kSource = SOFTGRASP_SOURCE_DIR;
const std::string kScene = (kSource / "config/scenes/liver.yaml").string();
const std::string kTarget = (kSource / "config/targets/liver_lift_keypoints.csv").string();

struct CliRun {
  int exit_code = -1;
  std::string out;
  std::string err;
};

fs::path scratch(const std::string& name) {
  const fs::path dir = fs::path(SOFTGRASP_CLI_TEST_DIR) / "scratch" / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::string read_text(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Runs the binary with `args` (already shell-quoted where needed).
CliRun run(const std::string& args, const std::string& name) {
  const fs::path err = scratch("stderr_" + name) / "stderr.txt";
  const std::string cmd = std::string("'") + SOFTGRASP_BINARY + "' " + args + " 2>'" + err.string() + "'";
  CliRun r;
  FILE* pipe = ::popen(cmd.c_str(), "r");
  if (pipe == nullptr) return r;
  std::array<char, 4096> buf{};
  std::size_t n = 0;
  while ((n = std::fread(buf.data(), 1, buf.size(), pipe)) > 0) r.out.append(buf.data(), n);
  const int status = ::pclose(pipe);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.err = read_text(err);
  return r;
}

/// The JSON document a command printed (a parse failure fails the test).
nlohmann::json parse_json(const std::string& text) {
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    ADD_FAILURE() << "not JSON (" << e.what() << "): " << text.substr(0, 600);
    return {};
  }
}

/// What a --json command printed; a non-zero exit fails the test.
nlohmann::json run_json(const std::string& args, const std::string& name) {
  const CliRun r = run(args + " --json", name);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return parse_json(r.out);
}

const std::string kSceneAndTarget = "--scene '" + kScene + "' --target-keypoints '" + kTarget + "'";

TEST(CliPlan, JsonOnTheShippedTargetChoosesNode284AndRanksEveryCandidate) {
  const nlohmann::json j = run_json("plan " + kSceneAndTarget, "plan");
  EXPECT_EQ(j.at("grasp_nodes"), nlohmann::json::array({284})) << j.dump().substr(0, 600);
  EXPECT_EQ(j.at("method"), "exact");
  EXPECT_EQ(j.at("linearisation"), "rest");

  const nlohmann::json& ranking = j.at("ranking");
  const softgrasp::fem::Scene scene = softgrasp::fem::load_scene(kScene);
  ASSERT_EQ(scene.candidate_nodes.size(), 20u);
  ASSERT_TRUE(ranking.is_array());
  EXPECT_EQ(ranking.size(), 20u);
  for (const softgrasp::fem::Tag tag : scene.tags_of(scene.candidate_nodes)) {
    const bool listed = std::any_of(ranking.begin(), ranking.end(), [&](const nlohmann::json& e) {
      return e.at("nodes") == nlohmann::json::array({tag});
    });
    EXPECT_TRUE(listed) << "candidate " << tag << " missing from the ranking";
  }
  // Best first: the first ranking entry is the chosen node.
  ASSERT_FALSE(ranking.empty());
  EXPECT_EQ(ranking.front().at("nodes"), nlohmann::json::array({284}));
  EXPECT_TRUE(j.at("notes").is_array());
  EXPECT_TRUE(j.at("timing_ms").contains("planning"));
}

TEST(CliPlan, SecantLinearisationIsReportedWithItsEstimateTime) {
  const nlohmann::json j = run_json("plan " + kSceneAndTarget + " --linearisation secant", "secant");
  EXPECT_EQ(j.at("linearisation"), "secant") << j.dump().substr(0, 600);
  EXPECT_EQ(j.at("grasp_nodes"), nlohmann::json::array({284}));
  EXPECT_GT(j.at("timing_ms").at("target_configuration").get<double>(), 0.0);
  const CliRun bad = run("plan " + kSceneAndTarget + " --linearisation tangent", "tangent");
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_NE(bad.err.find("--linearisation"), std::string::npos) << bad.err;
  EXPECT_NE(bad.err.find("expected rest or secant, got 'tangent'"), std::string::npos) << bad.err;
}

// Each choice is parsed at its option: an unknown value is a usage error
// (exit 2) that names the option, lists the choices and suggests the closest.
TEST(CliPlan, UnknownChoiceNamesTheOptionAndTheChoices) {
  const struct {
    std::string args;
    std::string message;
  } cases[] = {
      {"plan " + kSceneAndTarget + " --method sparce",
       "--method: expected auto, exact, sparse, paper or distance, got 'sparce'; did you mean 'sparse'?"},
      {"simulate " + kSceneAndTarget + " --grasp 284 --world-material rubber",
       "--world-material: expected linear, corotational or neohookean, got 'rubber'"},
      {"simulate " + kSceneAndTarget + " --grasp 284 --controller-update oracle",
       "--controller-update: expected model or world, got 'oracle'"},
  };
  for (const auto& c : cases) {
    const CliRun r = run(c.args, "choice");
    EXPECT_EQ(r.exit_code, 2) << c.args;
    EXPECT_NE(r.err.find(c.message), std::string::npos) << r.err;
  }
}

TEST(CliSimulate, JsonReportsAHistoryAndALowerTerminalError) {
  const nlohmann::json j = run_json("simulate " + kSceneAndTarget + " --grasp 284", "simulate");
  ASSERT_TRUE(j.at("error_history").is_array());
  EXPECT_FALSE(j.at("error_history").empty());
  const double initial = j.at("initial_error").get<double>();
  const double terminal = j.at("terminal_error").get<double>();
  EXPECT_GT(initial, 0.0);
  EXPECT_LT(terminal, 0.05 * initial);
  EXPECT_GE(j.at("steps").get<int>(), 1);
  EXPECT_EQ(j.at("world_material"), "neohookean");
  EXPECT_TRUE(j.at("chamfer_terminal").contains("distance"));
}

TEST(CliPlan, BadTargetIsANonZeroExitNamingTheFile) {
  const fs::path dir = scratch("bad_target");
  const fs::path bad = dir / "bad_keypoints.csv";
  std::ofstream(bad) << "x,y,z,tx,ty,tz\n0.1,0.05,nan,0.1,0.05,0.04\n";
  const CliRun r =
      run("plan --scene '" + kScene + "' --target-keypoints '" + bad.string() + "' --json", "bad");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("bad_keypoints.csv"), std::string::npos) << r.err;
  EXPECT_EQ(r.out.find("grasp_nodes"), std::string::npos) << "no plan on a bad target";

  const CliRun missing = run(
      "plan --scene '" + kScene + "' --target-keypoints '" + (dir / "nope.csv").string() + "'", "missing");
  EXPECT_NE(missing.exit_code, 0);
  EXPECT_NE(missing.err.find("nope.csv"), std::string::npos) << missing.err;
}

TEST(CliBench, PlannerTwoTrialsWritesItsCsvAndSummary) {
  const fs::path out = scratch("bench");
  const CliRun r = run("bench planner --scene '" + kScene +
                           "' --trials 2 --arms 1 --source libfem --seed 7 --no-plots "
                           "--out '" +
                           out.string() + "'",
                       "bench");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("target 2/2"), std::string::npos) << "progress on stderr: " << r.err;
  EXPECT_NE(r.out.find("liver_1arm_libfem"), std::string::npos) << "summary table: " << r.out;

  std::ifstream csv(out / "liver_1arm_libfem.csv");
  ASSERT_TRUE(csv) << "no CSV in " << out;
  std::string line;
  std::vector<std::string> lines;
  while (std::getline(csv, line)) lines.push_back(line);
  ASSERT_EQ(lines.size(), 3u);
  EXPECT_EQ(lines[0], softgrasp::validation::kBenchCsvHeader);
  const auto fields = [](const std::string& s) { return std::count(s.begin(), s.end(), ',') + 1; };
  EXPECT_EQ(fields(lines[1]), fields(lines[0]));
  EXPECT_EQ(fields(lines[2]), fields(lines[0]));
  EXPECT_EQ(lines[1].rfind("0,libfem,1,", 0), 0u) << lines[1];
  EXPECT_EQ(lines[2].rfind("1,libfem,1,", 0), 0u) << lines[2];
  EXPECT_TRUE(fs::exists(out / "liver_1arm_libfem_histories.csv"));
  EXPECT_TRUE(fs::exists(out / "liver_1arm_libfem_summary.json"));
  const nlohmann::json summary = parse_json(read_text(out / "summary.json"));
  ASSERT_TRUE(summary.is_array());
  ASSERT_EQ(summary.size(), 1u);
  EXPECT_EQ(summary[0].at("label"), "liver_1arm_libfem");
  EXPECT_TRUE(summary[0].contains("planner_oracle_agreement"));
  EXPECT_EQ(parse_json(read_text(out / "liver_1arm_libfem_summary.json")), summary[0]);

  // The same run judged again against its stored oracle: the same rows.
  const fs::path again = scratch("bench_again");
  const CliRun rr = run("bench planner --scene '" + kScene +
                            "' --trials 2 --arms 1 --source libfem --seed 7 --no-plots --oracle-from '" +
                            out.string() + "' --out '" + again.string() + "'",
                        "bench_again");
  ASSERT_EQ(rr.exit_code, 0) << rr.err;
  EXPECT_NE(rr.out.find("read back from"), std::string::npos) << rr.out;
  const auto column = [](const std::string& row, int k) {
    std::size_t b = 0;
    for (int i = 0; i < k; ++i) b = row.find(',', b) + 1;
    return row.substr(b, row.find(',', b) - b);
  };
  std::ifstream csv2(again / "liver_1arm_libfem.csv");
  std::vector<std::string> lines2;
  while (std::getline(csv2, line)) lines2.push_back(line);
  ASSERT_EQ(lines2.size(), 3u);
  for (std::size_t i = 1; i < 3; ++i) {
    for (const int k : {3, 7, 8, 9, 12}) {  // forced, planner, distance, oracle, oracle_es
      EXPECT_EQ(column(lines2[i], k), column(lines[i], k)) << "row " << i << " column " << k;
    }
  }
}

TEST(CliBench, HelpListsTheProtocolOptions) {
  const CliRun r = run("bench planner --help", "help");
  EXPECT_EQ(r.exit_code, 0);
  for (const char* option :
       {"--scene", "--trials", "--seed", "--arms", "--source", "--out", "--dual-trials"}) {
    EXPECT_NE(r.out.find(option), std::string::npos) << option;
  }
}

TEST(CliBench, UnknownSourceIsAUsageError) {
  const CliRun r = run("bench planner --source abaqus --trials 1", "usage");
  EXPECT_EQ(r.exit_code, 2);
}

// The plot script is looked up in the data directory relative to the
// executable (src/data_dir.hpp): in the build tree, the mirror of the
// installed share/softgrasp next to the binary. SOFTGRASP_DATA_DIR overrides.
TEST(CliBench, LooksForThePlotScriptInTheDataDirectory) {
  ::unsetenv("SOFTGRASP_DATA_DIR");
  const fs::path mirrored =
      (fs::path(SOFTGRASP_BINARY).parent_path() / SOFTGRASP_DATA_FROM_BINDIR / "plot_planner_bench.py")
          .lexically_normal();
  EXPECT_TRUE(fs::exists(mirrored)) << mirrored;
  const CliRun r = run("bench planner --help", "help_data_dir");
  EXPECT_NE(r.out.find(mirrored.string()), std::string::npos) << r.out;

  ::setenv("SOFTGRASP_DATA_DIR", "/opt/elsewhere/data", 1);
  const CliRun o = run("bench planner --help", "help_data_dir_env");
  ::unsetenv("SOFTGRASP_DATA_DIR");
  EXPECT_NE(o.out.find("/opt/elsewhere/data/plot_planner_bench.py"), std::string::npos) << o.out;
}

// Every number on the command line is parsed once at its option against its
// range (option_ranges.hpp): NaN, infinity, negatives, absurd sizes and
// Cyclone's "default domain" 0xffffffff are usage errors (exit 2) naming
// the option, the quantity and the range, never CLI11's
// "not in range 0.000000 to 1797...".
TEST(CliOptions, EveryBadNumberIsAUsageErrorNamingOptionAndRange) {
  const std::string solve = "solve --scene '" + kScene + "' --load 284:0,0,1";
  const std::string plan = "plan " + kSceneAndTarget;
  const std::string simulate = "simulate " + kSceneAndTarget + " --grasp 284";
  const std::string bench =
      "bench planner --scene '" + kScene + "' --no-plots --out '" + scratch("bad_numbers").string() + "'";
  const std::string goal = "goal --target-keypoints '" + kTarget + "'";
  const struct {
    std::string args;
    std::string message;
  } cases[] = {
      {solve + " --load-steps 1000000000",
       "--load-steps: expected a count of load steps (0: the solver's default) in [0, 1000], got 1000000000"},
      {goal + " --timeout nan", "--timeout: expected a number of seconds in (0, 3600], got nan"},
      {goal + " --arms 0", "--arms: expected a count of arms in [1, 2], got 0"},
      {"cmd pause --domain 4294967295", "--domain: expected a DDS domain id in [0, 230], got 4294967295"},
      {"cmd pause --timeout 0", "--timeout: expected a number of seconds in (0, 3600], got 0"},
      {"monitor --domain -1", "--domain: expected a DDS domain id in [0, 230], got -1"},
      {"monitor --timeout inf", "--timeout: expected a number of seconds (0: none) in [0, 604800], got inf"},
      {"monitor --count -1", "--count: expected a count of views (0: until Ctrl-C) in [0, 1000000], got -1"},
      {simulate + " --world-stiffness 1e-300",
       "--world-stiffness: expected a factor on the scene's Young's modulus in [0.01, 100], got 1e-300"},
      {simulate + " --max-steps 0",
       "--max-steps: expected a count of closed-loop steps in [1, 10000], got 0"},
      {simulate + " --step-bound nan",
       "--step-bound: expected a length in m (0: a quarter of the mean edge length) in [0, 0.1], got nan"},
      {plan + " --arms 3", "--arms: expected a count of arms in [1, 2], got 3"},
      {plan + " --force-bound inf",
       "--force-bound: expected a force bound in N (0: none) in [0, 10000], got inf"},
      {plan + " --refine -1", "--refine: expected a count of ranking entries (0: off) in [0, 1000], got -1"},
      {plan + " --top 0", "--top: expected a count of ranking entries in [1, 10000], got 0"},
      {plan + " --world-stiffness 0",
       "--world-stiffness: expected a factor on the scene's Young's modulus in [0.01, 100], got 0"},
      {bench + " --trials 0", "--trials: expected a count of targets in [1, 10000], got 0"},
      {bench + " --dual-trials 100000",
       "--dual-trials: expected a count of targets (0: as --trials) in [0, 10000], got 100000"},
      {bench + " --first-trial -3", "--first-trial: expected a target index in [0, 1000000], got -3"},
      {bench + " --seed -1", "--seed: expected a seed in [0, 18446744073709551615], got -1"},
      {bench + " --time-budget 1e300",
       "--time-budget: expected a number of seconds (0: none) in [0, 604800], got 1e300"},
      {bench + " --max-feature-motion 2",
       "--max-feature-motion: expected a fraction of the bounding-box diagonal (0: no bound) in [0, 1], got "
       "2"},
      {bench + " --refine-count 1e9",
       "--refine-count: expected a count of ranking entries (0: off) in [0, 1000], got 1e9"},
      {bench + " --max-steps twenty",
       "--max-steps: expected a count of closed-loop steps in [1, 10000], got 'twenty'"},
  };
  for (const auto& c : cases) {
    const CliRun r = run(c.args, "bad_number");
    EXPECT_EQ(r.exit_code, 2) << c.args << "\n" << r.err;
    EXPECT_NE(r.err.find(c.message), std::string::npos) << c.args << "\n" << r.err;
    EXPECT_EQ(r.err.find("not in range"), std::string::npos) << r.err;
  }
}

// The class, not the examples: in every subcommand's help, every numeric
// option shows its range after its type ("--timeout FLOAT:(0, 3600]").
TEST(CliOptions, EveryNumericOptionOfEverySubcommandHasARange) {
  const std::regex numeric(R"((--[a-z-]+) (INT|UINT|FLOAT)(:[\[(])?)");
  int seen = 0;
  for (const char* command :
       {"solve", "plan", "simulate", "bench planner", "monitor", "cmd", "goal", "mesh-info"}) {
    const CliRun r = run(std::string(command) + " --help", "help_ranges");
    EXPECT_EQ(r.exit_code, 0) << command;
    for (auto it = std::sregex_iterator(r.out.begin(), r.out.end(), numeric); it != std::sregex_iterator();
         ++it) {
      ++seen;
      EXPECT_TRUE((*it)[3].matched) << command << ": " << (*it)[1] << " has no range:\n" << r.out;
    }
  }
  EXPECT_GE(seen, 25) << "the numeric options of all subcommands";
}

TEST(CliSolve, ACsvIntoADirectoryFailsNamingItAndLeavesNoTemporary) {
  const fs::path dir = scratch("csv_dir");
  fs::create_directories(dir / "out");
  const CliRun r = run(
      "solve --scene '" + kScene + "' --load 284:0,0,1 --csv '" + (dir / "out").string() + "'", "csv_dir");
  EXPECT_EQ(r.exit_code, 3) << r.err;
  EXPECT_NE(r.err.find("--csv " + (dir / "out").string() + ": is a directory; expected a file name"),
            std::string::npos)
      << r.err;
  EXPECT_EQ(r.out.find("solve  "), std::string::npos) << "refused before the solve: " << r.out;
  std::vector<std::string> left;
  for (const auto& e : fs::recursive_directory_iterator(dir)) left.push_back(e.path().filename().string());
  EXPECT_EQ(left, std::vector<std::string>{"out"});
}

TEST(CliSolve, OutputsInAMissingDirectoryFailBeforeTheSolve) {
  const fs::path dir = scratch("missing_dir");
  for (const char* option : {"--out", "--csv"}) {
    const fs::path target = dir / "nope" / "result.vtu";
    const CliRun r =
        run("solve --scene '" + kScene + "' --load 284:0,0,1 " + option + " '" + target.string() + "'",
            "missing_dir");
    EXPECT_EQ(r.exit_code, 3) << r.err;
    EXPECT_NE(r.err.find(std::string(option) + " " + target.string() + ": the directory " +
                         (dir / "nope").string() + " does not exist"),
              std::string::npos)
        << r.err;
    EXPECT_EQ(r.out.find("solve  "), std::string::npos) << r.out;
  }
  EXPECT_TRUE(fs::is_empty(dir));
}

TEST(CliSolve, WritesItsOutputsWholeWithoutTemporaries) {
  const fs::path dir = scratch("outputs");
  const CliRun r = run("solve --scene '" + kScene + "' --load 284:0,0,1 --csv '" + (dir / "u.csv").string() +
                           "' --out '" + (dir / "u.vtu").string() + "'",
                       "outputs");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::set<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.insert(e.path().filename().string());
  EXPECT_EQ(names, (std::set<std::string>{"u.csv", "u.vtu"}));
  EXPECT_EQ(read_text(dir / "u.csv").rfind("tag,ux,uy,uz\n", 0), 0u);
}

TEST(CliSolve, ALoadOutsideItsRangeNamesTheComponent) {
  const CliRun r = run("solve --scene '" + kScene + "' --load 284:0,0,1e300", "load_range");
  EXPECT_EQ(r.exit_code, 3) << r.err;
  EXPECT_NE(
      r.err.find("--load '284:0,0,1e300': FZ: expected a force component in N in [-10000, 10000], got 1e300"),
      std::string::npos)
      << r.err;
  const CliRun nan = run("solve --scene '" + kScene + "' --load 284:nan,0,1", "load_nan");
  EXPECT_EQ(nan.exit_code, 3) << nan.err;
  EXPECT_NE(nan.err.find("FX: expected a force component in N in [-10000, 10000], got nan"),
            std::string::npos)
      << nan.err;
  const CliRun four = run("solve --scene '" + kScene + "' --load 284:0,0,1,2", "load_four");
  EXPECT_EQ(four.exit_code, 3) << four.err;
  EXPECT_NE(four.err.find("the force needs three numbers separated by ','"), std::string::npos) << four.err;
}

TEST(CliBench, AnOutputDirectoryThatIsAFileIsRefusedBeforeAnyRun) {
  const fs::path dir = scratch("bench_out_file");
  std::ofstream(dir / "results") << "not a directory\n";
  const CliRun r = run("bench planner --scene '" + kScene + "' --trials 1 --no-plots --out '" +
                           (dir / "results").string() + "'",
                       "bench_out_file");
  EXPECT_EQ(r.exit_code, 3) << r.err;
  EXPECT_NE(r.err.find("--out " + (dir / "results").string() + ": is a file; expected a directory"),
            std::string::npos)
      << r.err;
  EXPECT_EQ(r.err.find("target 1/1"), std::string::npos) << "no target was run: " << r.err;
}

TEST(CliSimulate, AGraspThatIsNotATagIsQuotedAndEscaped) {
  const CliRun r =
      run("simulate " + kSceneAndTarget + " --grasp \"284,$(printf '\\001\\033')\"", "grasp_bytes");
  EXPECT_EQ(r.exit_code, 3) << r.err;
  EXPECT_NE(r.err.find("--grasp '284,\\x01\\x1b': '\\x01\\x1b' is not a node tag"), std::string::npos)
      << r.err;
  EXPECT_EQ(r.err.find('\x1b'), std::string::npos) << "no raw control bytes in a message";
}

}  // namespace
