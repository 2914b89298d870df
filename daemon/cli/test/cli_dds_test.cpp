// `softgrasp monitor | cmd | goal` against a fake daemon endpoint (the DDS
// test peer in fake-daemon mode on a unique topic prefix). Every process
// wait is bounded.

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "support/child_process.hpp"
#include "support/dds_test_helpers.hpp"

namespace softgrasp::dds {
namespace {

using namespace std::chrono_literals;
using test::ChildProcess;
using ::testing::HasSubstr;

class CliDds : public ::testing::Test {
 protected:
  void SetUp() override {
    prefix_ = test::unique_prefix();
    daemon_ = std::make_unique<ChildProcess>(
        std::vector<std::string>{DDS_TEST_PEER, "fake-daemon", test::loopback_config(), prefix_, "60"});
    ASSERT_TRUE(daemon_->wait_for_output("ready", 20s)) << daemon_->output();
  }
  void TearDown() override {
    daemon_->terminate();
    EXPECT_EQ(daemon_->wait_exit(10s), 0);
  }

  struct Run {
    int code;
    std::string out;
  };
  Run softgrasp(std::vector<std::string> args, const std::string& prefix = {}) const {
    std::vector<std::string> argv = {SOFTGRASP_BINARY};
    argv.insert(argv.end(), args.begin(), args.end());
    argv.insert(argv.end(),
                {"--dds-config", test::loopback_config(), "--prefix", prefix.empty() ? prefix_ : prefix});
    ChildProcess p(argv);
    const int code = p.wait_exit(60s);
    return {code, p.output()};
  }

  std::string prefix_;
  std::unique_ptr<ChildProcess> daemon_;
};

TEST_F(CliDds, CmdAcceptedPrintsTheReplyAndExitsZero) {
  const Run r = softgrasp({"cmd", "pause", "--timeout", "20"});
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr("pause accepted: pause accepted"));
  EXPECT_TRUE(daemon_->wait_for_output("kind=pause", 5s));
}

TEST_F(CliDds, CmdRejectedExitsNonZero) {
  const Run r = softgrasp({"cmd", "resume", "--timeout", "20"});
  EXPECT_EQ(r.code, 4) << r.out;
  EXPECT_THAT(r.out, HasSubstr("resume rejected: not paused"));
}

TEST_F(CliDds, CmdWithoutADaemonTimesOut) {
  const Run r = softgrasp({"cmd", "start", "--timeout", "1"}, prefix_ + "_nobody");
  EXPECT_EQ(r.code, 5) << r.out;
}

TEST_F(CliDds, UnknownCommandIsAUsageError) {
  const Run r = softgrasp({"cmd", "explode"});
  EXPECT_EQ(r.code, 2) << r.out;
}

TEST_F(CliDds, GoalFromKeyPointsReachesTheDaemon) {
  const std::string csv = std::string(SOFTGRASP_SOURCE_DIR) + "/config/targets/liver_lift_keypoints.csv";
  // Data rows: not the header, not comments, not blank.
  std::ifstream in(csv);
  int rows = -1;  // the header
  for (std::string line; std::getline(in, line);) {
    if (!line.empty() && line[0] != '#') ++rows;
  }
  ASSERT_GT(rows, 0);
  const Run r =
      softgrasp({"goal", "--target-keypoints", csv, "--arms", "2", "--method", "exact", "--timeout", "20"});
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_TRUE(daemon_->wait_for_output("key_points=" + std::to_string(rows), 10s)) << daemon_->output();
  EXPECT_THAT(daemon_->output(), HasSubstr("arms=2 method=exact"));
  EXPECT_THAT(r.out, HasSubstr(std::to_string(rows) + " key point(s), 2 arm(s), requested method: exact"));
}

// auto is the daemon's to resolve: the CLI says what was asked, and the
// method it prints as a fact is the one in the daemon's answer.
TEST_F(CliDds, GoalPrintsTheMethodTheDaemonWillRun) {
  const std::string csv = std::string(SOFTGRASP_SOURCE_DIR) + "/config/targets/liver_lift_keypoints.csv";
  const Run r = softgrasp({"goal", "--target-keypoints", csv, "--method", "auto", "--timeout", "20"});
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr("requested method: auto"));
  EXPECT_THAT(r.out,
              ::testing::ContainsRegex("goal [0-9]+ accepted: goal accepted: [0-9]+ features, method exact"));
  EXPECT_THAT(r.out, ::testing::Not(HasSubstr("method auto")));
}

// The goal waits for the daemon's answer (a CommandReply with the goal's
// request id) and exits by it: 0 accepted, 4 rejected (reason printed).
TEST_F(CliDds, GoalAcceptedPrintsTheDaemonsAnswerAndExitsZero) {
  const std::string csv = std::string(SOFTGRASP_SOURCE_DIR) + "/config/targets/liver_lift_keypoints.csv";
  const Run r = softgrasp({"goal", "--target-keypoints", csv, "--timeout", "20"});
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_THAT(r.out, ::testing::ContainsRegex("goal [0-9]+ accepted: goal accepted: [0-9]+ features"));
}

TEST_F(CliDds, GoalRejectedPrintsTheReasonAndExitsFour) {
  const auto xyz = std::filesystem::temp_directory_path() / (std::to_string(::getpid()) + "_small_goal.xyz");
  {
    std::ofstream out(xyz);
    for (int i = 0; i < 3; ++i) out << 0.01 * i << " 0.0 0.25\n";
  }
  const Run r = softgrasp({"goal", "--target-cloud", xyz.string(), "--timeout", "20"});
  std::filesystem::remove(xyz);
  EXPECT_EQ(r.code, 4) << r.out;
  EXPECT_THAT(r.out, ::testing::ContainsRegex(
                         "goal [0-9]+ rejected: goal rejected: 3 cloud points, at least 10 needed"));
}

// Without --method the goal names none; what is printed is what the daemon uses.
TEST_F(CliDds, GoalWithoutAMethodSaysTheDaemonsDefault) {
  const std::string csv = std::string(SOFTGRASP_SOURCE_DIR) + "/config/targets/liver_lift_keypoints.csv";
  const Run r = softgrasp({"goal", "--target-keypoints", csv, "--timeout", "20"});
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr("requested method: the daemon's default (control.default_method)"));
  EXPECT_THAT(r.out, HasSubstr("features, method exact"));
  EXPECT_THAT(r.out, ::testing::Not(HasSubstr("method auto")));
  EXPECT_TRUE(daemon_->wait_for_output("method= key_points", 10s)) << daemon_->output();
}

// A daemon that takes the goal but never answers: exit 5, not 0.
TEST_F(CliDds, GoalWithoutAnAnswerTimesOut) {
  const std::string silent_prefix = prefix_ + "_silent";
  ChildProcess silent(
      {DDS_TEST_PEER, "fake-daemon", test::loopback_config(), silent_prefix, "60", "silent-goals"});
  ASSERT_TRUE(silent.wait_for_output("ready", 20s)) << silent.output();
  const std::string csv = std::string(SOFTGRASP_SOURCE_DIR) + "/config/targets/liver_lift_keypoints.csv";
  const Run r = softgrasp({"goal", "--target-keypoints", csv, "--timeout", "3"}, silent_prefix);
  EXPECT_EQ(r.code, 5) << r.out;  // the reason, "no reply to the goal (request N) within 3 s", is on stderr
  EXPECT_THAT(r.out, ::testing::ContainsRegex("goal [0-9]+ sent: "));
  EXPECT_THAT(r.out, ::testing::Not(HasSubstr("accepted")));
  EXPECT_TRUE(silent.wait_for_output("key_points=", 5s))
      << "the goal reached the daemon: " << silent.output();
  silent.terminate();
  EXPECT_EQ(silent.wait_exit(10s), 0);
}

TEST_F(CliDds, GoalFromACloudIsThinnedToTheTopicBound) {
  const std::string ply =
      std::string(SOFTGRASP_SOURCE_DIR) + "/config/targets/liver_lift_cloud.ply";  // 6000 points
  const Run r = softgrasp({"goal", "--target-cloud", ply, "--timeout", "20"});
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_TRUE(daemon_->wait_for_output("cloud=3000", 10s)) << daemon_->output();
  EXPECT_THAT(daemon_->output(), HasSubstr("key_points=0"));
}

TEST_F(CliDds, GoalFromASmallCloudKeepsEveryPoint) {
  const auto xyz = std::filesystem::temp_directory_path() / (std::to_string(::getpid()) + "_goal.xyz");
  {
    std::ofstream out(xyz);
    for (int i = 0; i < 10; ++i) out << 0.01 * i << " 0.0 " << 0.25 << "\n";
  }
  const Run r = softgrasp({"goal", "--target-cloud", xyz.string(), "--timeout", "20"});
  std::filesystem::remove(xyz);
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_TRUE(daemon_->wait_for_output("cloud=10 first_target_z=0.250000", 10s)) << daemon_->output();
}

TEST_F(CliDds, GoalNeedsExactlyOneTarget) {
  EXPECT_EQ(softgrasp({"goal"}).code, 3);
  const Run bad = softgrasp({"goal", "--target-keypoints", "/nonexistent/k.csv", "--timeout", "1"});
  EXPECT_EQ(bad.code, 3);
}

TEST_F(CliDds, MonitorOnceShowsModeLoopAndHealth) {
  const Run r = softgrasp({"monitor", "--once", "--timeout", "20"});
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr("mode  planned"));
  EXPECT_THAT(r.out, HasSubstr("softgraspd"));
  EXPECT_THAT(r.out, HasSubstr("fake daemon"));
}

// --once waits for the loop statistics too, and shows the latest replies
// to commands and goals (transient local: also those sent before it started).
TEST_F(CliDds, MonitorOnceShowsLoopStatisticsAndReplies) {
  ASSERT_EQ(softgrasp({"cmd", "pause", "--timeout", "20"}).code, 0);
  ASSERT_EQ(softgrasp({"cmd", "resume", "--timeout", "20"}).code, 4);
  const Run r = softgrasp({"monitor", "--once", "--timeout", "20"});
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr("loop  period 2.000 ms"));
  EXPECT_THAT(r.out, ::testing::ContainsRegex("request [0-9]+ +accepted: pause accepted"));
  EXPECT_THAT(r.out, ::testing::ContainsRegex("request [0-9]+ +rejected: not paused"));
}

// e_f is a sum of squared distances (m^2): shown as such, and as an RMS in
// mm over the state's features; the state's RMS error in mm.
TEST_F(CliDds, MonitorShowsErrorsInTheirUnits) {
  const Run r = softgrasp({"monitor", "--once", "--timeout", "20"});
  EXPECT_EQ(r.code, 0) << r.out;
  // 6.2e-7 m^2 over 3 features: sqrt(6.2e-7 / 3) = 0.455 mm.
  EXPECT_THAT(r.out, HasSubstr("predicted e_f 6.2e-07 m^2 (rms 0.455 mm over 3 features)"));
  // The fake state: RMS 4 mm, e_s not set.
  EXPECT_THAT(r.out, HasSubstr("rms feature error 4.000 mm"));
  EXPECT_THAT(r.out, HasSubstr("Chamfer - (no cloud)"));
}

TEST_F(CliDds, MonitorCountEndsAfterNViewsWithLoopStatistics) {
  const Run r = softgrasp({"monitor", "--count", "20", "--timeout", "30"});
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr("loop  period 2.000 ms"));
  EXPECT_THAT(r.out, HasSubstr("last transition  idle -> planned: fake plan ready"));
}

TEST_F(CliDds, MonitorWithNothingToSeeTimesOut) {
  const Run r = softgrasp({"monitor", "--timeout", "1"}, prefix_ + "_nobody");
  EXPECT_EQ(r.code, 5) << r.out;
}

TEST_F(CliDds, MissingDdsConfigIsAnInputError) {
  ChildProcess p(
      {SOFTGRASP_BINARY, "cmd", "stop", "--dds-config", "/nonexistent/cyclone.xml", "--timeout", "1"});
  EXPECT_EQ(p.wait_exit(30s), 3);
}

}  // namespace
}  // namespace softgrasp::dds
