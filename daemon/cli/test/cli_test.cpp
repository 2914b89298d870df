// The `softgrasp` command line as a user runs it: the
// built binary on the shipped liver scene and target. plan --json names the
// grasp node and ranks every candidate; simulate --json reports a decreasing
// error; a bad target is a non-zero exit naming the file; bench planner
// writes its CSV with the documented header.

#include <gtest/gtest.h>
#include <stdlib.h>
#include <sys/wait.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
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

double json_number(const std::string& json, const std::string& key) {
  const std::regex re("\"" + key + "\":\\s*([-+0-9.eE]+)");
  std::smatch m;
  if (!std::regex_search(json, m, re)) {
    ADD_FAILURE() << "no number for " << key;
    return 0.0;
  }
  return std::stod(m[1].str());
}

TEST(CliPlan, JsonOnTheShippedTargetChoosesNode284AndRanksEveryCandidate) {
  const CliRun r = run("plan --scene '" + kScene + "' --target-keypoints '" + kTarget + "' --json", "plan");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(std::regex_search(r.out, std::regex(R"re("grasp_nodes":\s*\[\s*284\s*\])re")))
      << r.out.substr(0, 600);

  const std::size_t begin = r.out.find("\"ranking\"");
  ASSERT_NE(begin, std::string::npos);
  const std::string ranking = r.out.substr(begin, r.out.find("\"notes\"", begin) - begin);
  const softgrasp::fem::Scene scene = softgrasp::fem::load_scene(kScene);
  ASSERT_EQ(scene.candidate_nodes.size(), 20u);
  int entries = 0;
  const std::regex entry_re(R"re("nodes":\s*\[)re");
  for (auto it = std::sregex_iterator(ranking.begin(), ranking.end(), entry_re); it != std::sregex_iterator();
       ++it) {
    ++entries;
  }
  EXPECT_EQ(entries, 20);
  for (const softgrasp::fem::Tag tag : scene.tags_of(scene.candidate_nodes)) {
    EXPECT_TRUE(
        std::regex_search(ranking, std::regex("\"nodes\":\\s*\\[\\s*" + std::to_string(tag) + "\\s*\\]")))
        << "candidate " << tag << " missing from the ranking";
  }
  // Best first: the first ranking entry is the chosen node.
  EXPECT_TRUE(
      std::regex_search(ranking, std::regex(R"re(^"ranking":\s*\[\s*\{\s*"nodes":\s*\[\s*284\s*\])re")))
      << ranking.substr(0, 200);
}

TEST(CliPlan, SecantLinearisationIsReportedWithItsEstimateTime) {
  const CliRun r =
      run("plan --scene '" + kScene + "' --target-keypoints '" + kTarget + "' --linearisation secant --json",
          "secant");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(std::regex_search(r.out, std::regex(R"re("linearisation":\s*"secant")re")))
      << r.out.substr(0, 600);
  EXPECT_TRUE(std::regex_search(r.out, std::regex(R"re("grasp_nodes":\s*\[\s*284\s*\])re")));
  std::smatch m;
  ASSERT_TRUE(std::regex_search(r.out, m, std::regex(R"re("target_configuration":\s*([0-9.eE+-]+))re")));
  EXPECT_GT(std::stod(m[1].str()), 0.0);
  const CliRun bad =
      run("plan --scene '" + kScene + "' --target-keypoints '" + kTarget + "' --linearisation tangent",
          "tangent");
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_NE(bad.err.find("--linearisation"), std::string::npos) << bad.err;
}

TEST(CliSimulate, JsonReportsAHistoryAndALowerTerminalError) {
  const CliRun r =
      run("simulate --scene '" + kScene + "' --target-keypoints '" + kTarget + "' --grasp 284 --json",
          "simulate");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("\"error_history\""), std::string::npos);
  const double initial = json_number(r.out, "initial_error");
  const double terminal = json_number(r.out, "terminal_error");
  EXPECT_GT(initial, 0.0);
  EXPECT_LT(terminal, 0.05 * initial);
  EXPECT_GE(json_number(r.out, "steps"), 1.0);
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
  EXPECT_NE(read_text(out / "summary.json").find("\"planner_oracle_agreement\""), std::string::npos);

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

}  // namespace
