// softgraspd as a process: --check-config verdicts and exit codes, READY=1
// and STATUS= on a fake NOTIFY_SOCKET, SIGTERM → exit 0, --duration stops.
// Bounds here are generous timeouts that only catch hangs.

#include <fcntl.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cctype>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <optional>
#include <ostream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "softgrasp/ipc/clock.hpp"
#include "softgrasp/ipc/payloads.hpp"
#include "softgrasp/ipc/ring_channel.hpp"
#include "softgrasp/ipc/segment_name.hpp"
#include "softgrasp/test_support/test_files.hpp"

extern char** environ;

namespace {

namespace fs = std::filesystem;
using ::testing::AnyOf;
using ::testing::HasSubstr;
using namespace std::chrono_literals;

const std::string kMockCell = SOFTGRASP_SOURCE_DIR "/config/cells/mock_liver.yaml";

using softgrasp::test_support::TempDir;

std::string read_file(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// A softgraspd child process with stdout/stderr in files.
class Daemon {
 public:
  Daemon(const TempDir& dir, std::vector<std::string> args, const std::string& notify_socket = {})
      : out_(dir.path() / "stdout.txt"), err_(dir.path() / "stderr.txt") {
    args.insert(args.begin(), SOFTGRASPD_PATH);
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    std::vector<std::string> env_store;
    for (char** e = environ; *e != nullptr; ++e) {
      if (std::strncmp(*e, "NOTIFY_SOCKET=", 14) != 0 && std::strncmp(*e, "WATCHDOG_", 9) != 0)
        env_store.emplace_back(*e);
    }
    if (!notify_socket.empty()) env_store.push_back("NOTIFY_SOCKET=" + notify_socket);
    std::vector<char*> envp;
    for (auto& e : env_store) envp.push_back(e.data());
    envp.push_back(nullptr);
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, out_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_addopen(&fa, 2, err_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    // The child starts with the default signal mask, whatever this test's is.
    posix_spawnattr_t attr;
    posix_spawnattr_init(&attr);
    sigset_t none;
    sigemptyset(&none);
    posix_spawnattr_setsigmask(&attr, &none);
    posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETSIGMASK);
    if (posix_spawn(&pid_, SOFTGRASPD_PATH, &fa, &attr, argv.data(), envp.data()) != 0) pid_ = -1;
    posix_spawn_file_actions_destroy(&fa);
    posix_spawnattr_destroy(&attr);
  }
  ~Daemon() {
    if (pid_ > 0 && !status_) {
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
    }
  }
  Daemon(const Daemon&) = delete;
  Daemon& operator=(const Daemon&) = delete;

  [[nodiscard]] bool started() const { return pid_ > 0; }
  void signal(int sig) const { kill(pid_, sig); }
  /// The exit code, or nothing if it did not exit normally within `timeout`.
  std::optional<int> wait(std::chrono::milliseconds timeout) {
    const auto end = std::chrono::steady_clock::now() + timeout;
    while (!status_) {
      int st = 0;
      const pid_t r = waitpid(pid_, &st, WNOHANG);
      if (r == pid_) {
        status_ = st;
        break;
      }
      if (std::chrono::steady_clock::now() > end) return std::nullopt;
      std::this_thread::sleep_for(10ms);
    }
    if (!WIFEXITED(*status_)) return std::nullopt;
    return WEXITSTATUS(*status_);
  }
  [[nodiscard]] std::string out() const { return read_file(out_); }
  [[nodiscard]] std::string err() const { return read_file(err_); }

 private:
  fs::path out_, err_;
  pid_t pid_ = -1;
  std::optional<int> status_;
};

/// A unix datagram socket standing in for systemd's NOTIFY_SOCKET.
class NotifySocket {
 public:
  explicit NotifySocket(fs::path path) : path_(std::move(path)) {
    fd_ = socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    sockaddr_un addr{};
    addr.sun_family = AF_UNIX;
    std::strncpy(addr.sun_path, path_.c_str(), sizeof(addr.sun_path) - 1);
    if (bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) != 0) ADD_FAILURE() << "bind " << path_;
  }
  ~NotifySocket() { close(fd_); }
  NotifySocket(const NotifySocket&) = delete;
  NotifySocket& operator=(const NotifySocket&) = delete;
  [[nodiscard]] const fs::path& path() const { return path_; }
  /// Messages until one contains `what` (true) or `timeout` passes (false).
  bool wait_for(const std::string& what, std::chrono::milliseconds timeout,
                std::vector<std::string>* seen = nullptr) {
    const auto end = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < end) {
      pollfd p{fd_, POLLIN, 0};
      if (poll(&p, 1, 50) <= 0) continue;
      char buf[4096];
      const ssize_t n = recv(fd_, buf, sizeof(buf), 0);
      if (n <= 0) continue;
      std::string msg(buf, static_cast<std::size_t>(n));
      if (seen != nullptr) seen->push_back(msg);
      if (msg.find(what) != std::string::npos) return true;
    }
    return false;
  }

 private:
  fs::path path_;
  int fd_ = -1;
};

/// A cell config in `dir` on the shipped liver scene, with `extra` YAML appended.
// Each test's cell gets its own name (the shm channels are named after it)
// and DDS topic prefix, so tests running in parallel never share a channel
// ("already has a live producer") or a topic.
/// The cell name (and DDS topic prefix) unique to `dir` and this process,
/// so parallel tests never share a shm segment or a topic.
std::string unique_cell_name(const TempDir& dir) {
  std::string unique = dir.path().filename().string();  // softgrasp_test_XXXXXX
  for (char& ch : unique) {
    if (std::isalnum(static_cast<unsigned char>(ch)) == 0) ch = '_';
  }
  return unique + "_" + std::to_string(::getpid());
}

/// The mappings of a test cell written by write_cell_with.
struct CellMaps {
  std::string realtime = "{policy: best_effort, mlockall: false}";
  std::string dds;  ///< "": {topic_prefix: <the cell name>}
};

/// A cell named unique_cell_name(dir) on the liver scene with `maps`, then `extra`.
fs::path write_cell_with(const TempDir& dir, const CellMaps& maps, const std::string& extra = "") {
  const std::string unique = unique_cell_name(dir);
  const std::string dds = maps.dds.empty() ? "{topic_prefix: " + unique + "}" : maps.dds;
  return dir.write("cell.yaml", "name: " + unique +
                                    "\nscene: " SOFTGRASP_SOURCE_DIR "/config/scenes/liver.yaml\nrealtime: " +
                                    maps.realtime + "\ndds: " + dds + "\n" + extra);
}

fs::path write_cell(const TempDir& dir, const std::string& extra) { return write_cell_with(dir, {}, extra); }

/// Every cell of this file is named `..._<pid>` (write_cell): at the end
/// of the test program, nothing of them may be left in /dev/shm but the
/// daemon's command rings, which outlive it by design (a reader then sees
/// a closed producer). Those are removed; anything else is a failure (a
/// test that did not clean up), and removed too.
class ShmLeftovers : public ::testing::Environment {
 public:
  void TearDown() override {
    const std::string ours = "_" + std::to_string(::getpid()) + ".";
    std::error_code ec;
    for (const auto& e : fs::directory_iterator("/dev/shm", ec)) {
      const std::string file = e.path().filename().string();
      if (file.rfind("softgrasp.", 0) != 0 || file.find(ours) == std::string::npos) continue;
      const bool ring = file.size() > 16 && file.compare(file.size() - 16, 16, ".gripper_command") == 0;
      if (!ring) ADD_FAILURE() << "left in /dev/shm: " << file;
      fs::remove_all(e.path(), ec);
    }
  }
};
const auto* const kShmLeftovers = ::testing::AddGlobalTestEnvironment(new ShmLeftovers);

TEST(SoftgraspdCheckConfig, ShippedMockCellPasses) {
  TempDir dir;
  Daemon d(dir, {"--config", kMockCell, "--check-config"});
  ASSERT_TRUE(d.started());
  EXPECT_EQ(d.wait(60s), 0) << d.err();
  EXPECT_THAT(d.out(), HasSubstr("OK"));
  EXPECT_THAT(d.out(), HasSubstr("mock_liver"));
}

TEST(SoftgraspdCheckConfig, BadKeyExitsTwoNamingFileAndKey) {
  TempDir dir;
  const fs::path cell = dir.write("bad.yaml", "scene: " SOFTGRASP_SOURCE_DIR
                                              "/config/scenes/liver.yaml\n"
                                              "realtime:\n  policy: fast\n");
  Daemon d(dir, {"--config", cell.string(), "--check-config"});
  EXPECT_EQ(d.wait(60s), 2);
  EXPECT_THAT(d.err(),
              HasSubstr(cell.string() + ": realtime.policy: expected enforce or best_effort, got 'fast'"));
  EXPECT_EQ(d.out(), "");
}

TEST(SoftgraspdCheckConfig, BadSceneExitsTwoNamingTheScene) {
  TempDir dir;
  const fs::path scene = dir.write(
      "scene.yaml", "mesh: " SOFTGRASP_SOURCE_DIR
                    "/config/scenes/liver.msh\n"
                    "material: {model: rubber, young_modulus: 1e5, poisson_ratio: 0.3}\n"
                    "fixed: {physical_group: fixed}\ncandidates: {auto: 5}\nfeatures: {auto: 10}\n");
  const fs::path cell = dir.write("cell.yaml", "scene: scene.yaml\n");
  Daemon d(dir, {"--config", cell.string(), "--check-config"});
  EXPECT_EQ(d.wait(60s), 2);
  EXPECT_THAT(d.err(), HasSubstr("invalid configuration"));
  EXPECT_THAT(d.err(), HasSubstr(scene.string() + ": material.model"));
}

TEST(SoftgraspdCheckConfig, MissingConfigFileExitsTwo) {
  TempDir dir;
  Daemon d(dir, {"--config", (dir.path() / "nope.yaml").string(), "--check-config"});
  EXPECT_EQ(d.wait(60s), 2);
  EXPECT_THAT(d.err(), HasSubstr("nope.yaml: cannot open cell config"));
}

TEST(SoftgraspdCheckConfig, TooFewFileDescriptorsIsASystemFailureNotABadConfig) {
  // A good config under a tiny descriptor limit: exit 1 (restartable), not
  // 2 ("fix the file"), and no crash inside Cyclone DDS.
  TempDir dir;
  rlimit saved{};
  ASSERT_EQ(::getrlimit(RLIMIT_NOFILE, &saved), 0);
  for (const rlim_t limit : {rlim_t{6}, rlim_t{10}, rlim_t{30}}) {
    rlimit low = saved;
    low.rlim_cur = limit;
    ASSERT_EQ(::setrlimit(RLIMIT_NOFILE, &low), 0);
    Daemon d(dir, {"--config", kMockCell, "--check-config"});  // the child inherits the limit
    ASSERT_EQ(::setrlimit(RLIMIT_NOFILE, &saved), 0);
    ASSERT_TRUE(d.started());
    EXPECT_EQ(d.wait(60s), 1) << "limit " << limit << ": " << d.err();
    EXPECT_THAT(d.err(), AnyOf(HasSubstr("Too many open files"), HasSubstr("file descriptors free")))
        << "limit " << limit;
  }
}

TEST(SoftgraspdCheckConfig, BadConfigStartsNothing) {
  // Without --check-config too: exit 2 and no READY=1.
  TempDir dir;
  NotifySocket sock(dir.path() / "notify.sock");
  const fs::path cell = write_cell(dir, "loop_rate_hz: -5\n");
  Daemon d(dir, {"--config", cell.string()}, sock.path().string());
  EXPECT_EQ(d.wait(60s), 2);
  EXPECT_THAT(d.err(), HasSubstr("loop_rate_hz"));
  EXPECT_FALSE(sock.wait_for("READY=1", 200ms));
}

// What --check-config passes, the daemon starts with: everything the
// daemon would refuse at start is refused here, exit 2, naming the key.
struct RefusedCase {
  const char* name;
  std::string yaml;    ///< appended to write_cell's config
  const char* needle;  ///< in stderr
};

/// gtest prints the case by its name, not as 48 raw bytes.
void PrintTo(const RefusedCase& c, std::ostream* os) { *os << c.name; }

class SoftgraspdCheckConfigRefuses : public ::testing::TestWithParam<RefusedCase> {};

TEST_P(SoftgraspdCheckConfigRefuses, WhatWouldStopTheDaemon) {
  TempDir dir;
  const fs::path cell = write_cell(dir, GetParam().yaml);
  Daemon d(dir, {"--config", cell.string(), "--check-config"});
  EXPECT_EQ(d.wait(60s), 2) << d.out() << d.err();
  EXPECT_THAT(d.err(), HasSubstr("invalid configuration"));
  EXPECT_THAT(d.err(), HasSubstr(GetParam().needle));
  EXPECT_EQ(d.out(), "");
}

INSTANTIATE_TEST_SUITE_P(
    EachClass, SoftgraspdCheckConfigRefuses,
    ::testing::Values(
        RefusedCase{"channel_slash", "channels: {key_points: a/b}\n", "channels.key_points"},
        RefusedCase{"channel_dotdot", "channels: {arm_state: ../.., gripper_command: c}\n",
                    "channels.arm_state[0]"},
        RefusedCase{"channel_too_long", "channels: {gripper_command: " + std::string(300, 'c') + "}\n",
                    "fits the shm name limit"},
        RefusedCase{"channel_duplicate", "channels: {arm_state: x, gripper_command: x}\n",
                    "which channels.arm_state[0] uses too"},
        RefusedCase{"channel_cloud", "channels: {cloud: 'c d'}\n", "channels.cloud"},
        RefusedCase{"observation_timeout", "safety: {observation_timeout_s: 1e300}\n",
                    "safety.observation_timeout_s"},
        RefusedCase{"mesh_origin", "mesh_origin_in_cell_m: [1e308, 0, 0]\n", "mesh_origin_in_cell_m[0]"},
        RefusedCase{"loop_rate", "loop_rate_hz: 1e-12\n", "loop_rate_hz"}),
    [](const ::testing::TestParamInfo<RefusedCase>& p) { return std::string(p.param.name); });

TEST(SoftgraspdCheckConfig, DdsSettingsTheDaemonWouldRefuse) {
  struct Case {
    std::string dds;
    std::string needle;
  };
  TempDir dir;
  const fs::path bad = dir.write("bad.xml", "<CycloneDDS><Domain><Bogus>1</Bogus></Domain></CycloneDDS>\n");
  const Case cases[] = {
      {"{config_file: bad.xml}", bad.string() + ": Cyclone DDS rejected the configuration"},
      {"{topic_prefix: '//'}", "dds.topic_prefix"},
      {"{topic_prefix: 'a b'}", "dds.topic_prefix"},
      {"{topic_prefix: " + std::string(5000, 'p') + "}", "at most 200 characters"},
      // Passed once, then the daemon never exited (Cyclone's timed-event
      // thread spinning on a ~0 deadline, SIGTERM ignored).
      {"{stats_period_s: 1e-300}", "dds.stats_period_s"},
  };
  for (const Case& c : cases) {
    const fs::path cell = write_cell_with(dir, {.dds = c.dds});
    Daemon d(dir, {"--config", cell.string(), "--check-config"});
    EXPECT_EQ(d.wait(60s), 2) << c.dds << "\n" << d.err();
    EXPECT_THAT(d.err(), HasSubstr(c.needle)) << c.dds;
  }
  const fs::path good =
      write_cell_with(dir, {.dds = "{config_file: " SOFTGRASP_SOURCE_DIR "/config/dds/loopback.xml}"});
  Daemon ok(dir, {"--config", good.string(), "--check-config"});
  EXPECT_EQ(ok.wait(60s), 0) << ok.err();
}

/// The cell name write_cell gave `cell` (its `name:` line).
std::string cell_name(const fs::path& cell) {
  const std::string text = read_file(cell);
  const std::size_t at = text.find("name: ") + 6;
  return text.substr(at, text.find('\n', at) - at);
}

/// /dev/shm/softgrasp.<cell>.<channel>, removed (file, directory or link) at the end.
class ShmPath {
 public:
  ShmPath(const std::string& cell, const std::string& channel)
      : path_("/dev/shm/softgrasp." + cell + "." + channel) {}
  ~ShmPath() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  ShmPath(const ShmPath&) = delete;
  ShmPath& operator=(const ShmPath&) = delete;
  [[nodiscard]] const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

// A setup conflict a restart cannot fix exits 4 (RestartPreventExitStatus),
// not 1 (a restart loop under Restart=on-failure): a second daemon on the
// same cell, and a directory or a symlink where a channel's segment goes.
TEST(SoftgraspdSetupConflict, SecondDaemonOnTheCellExitsFour) {
  TempDir dir;
  NotifySocket sock(dir.path() / "notify.sock");
  const fs::path cell = write_cell(dir, "");
  const ShmPath ring(cell_name(cell), "gripper_command");
  Daemon first(dir, {"--config", cell.string()}, sock.path().string());
  ASSERT_TRUE(sock.wait_for("READY=1", 60s)) << first.err();
  TempDir dir2;
  Daemon second(dir2, {"--config", cell.string()});
  EXPECT_EQ(second.wait(60s), 4) << second.err();
  EXPECT_THAT(second.err(), HasSubstr("setup conflict"));
  EXPECT_THAT(second.err(), HasSubstr("already has a live producer"));
  first.signal(SIGTERM);
  EXPECT_EQ(first.wait(15s), 0) << first.err();
}

TEST(SoftgraspdSetupConflict, DirectoryOrSymlinkInPlaceOfAChannelExitsFour) {
  TempDir dir;
  const fs::path cell = write_cell(dir, "");
  const ShmPath ring(cell_name(cell), "gripper_command");
  fs::create_directory(ring.path());
  Daemon d(dir, {"--config", cell.string()});
  EXPECT_EQ(d.wait(60s), 4) << d.err();
  EXPECT_THAT(d.err(), HasSubstr(ring.path().string() + " is a directory, not a shared-memory segment"));
  fs::remove(ring.path());
  fs::create_symlink("/tmp", ring.path());
  Daemon d2(dir, {"--config", cell.string()});
  EXPECT_EQ(d2.wait(60s), 4) << d2.err();
  EXPECT_THAT(d2.err(), HasSubstr(ring.path().string() + " is a symbolic link"));
}

// A junk or foreign file where a channel the daemon reads goes: the daemon
// runs (the producer may replace it), and the ipc layer's reason reaches
// the log and Health, not just "absent".
TEST(SoftgraspdRun, JunkChannelFilesAreReportedWithTheirReason) {
  TempDir dir;
  const std::string name = unique_cell_name(dir);
  const fs::path cfg = write_cell_with(dir, {.dds = "{topic_prefix: " + name + ", stats_period_s: 0.2}"});
  const ShmPath keypoints(name, "keypoints");
  const ShmPath arm(name, "arm_state");
  const ShmPath ring(name, "gripper_command");
  fs::create_directory(keypoints.path());
  std::ofstream(arm.path()) << std::string(4096, 'x');  // junk: no channel header
  Daemon d(dir, {"--config", cfg.string(), "--duration", "1.5"});
  EXPECT_EQ(d.wait(60s), 0) << d.err();
  EXPECT_THAT(d.err(), HasSubstr("health camera: ERROR: key points incompatible (/softgrasp." + name +
                                 ".keypoints): not a shared-memory segment: expected a regular file, found a "
                                 "directory"));
  EXPECT_THAT(d.err(),
              HasSubstr("health arm0: ERROR: state incompatible (/softgrasp." + name +
                        ".arm_state): magic: expected 0x5244484350494753, found 0x7878787878787878"));
}

// The daemon queues a move for each arm every tick, driver or not. An arm
// driver that dies and is restarted (here: a ring consumer closed, then a
// new one) is never handed the moves queued while it was down: its first
// command is one the daemon wrote after it attached (the ring's reader drops
// the backlog on its first attach, docs/ipc.md "Crash and restart").
TEST(SoftgraspdRun, RestartedArmDriverGetsNoQueuedMove) {
  TempDir dir;
  NotifySocket sock(dir.path() / "notify.sock");
  const fs::path cell = write_cell(dir, "loop_rate_hz: 200\n");
  Daemon d(dir, {"--config", cell.string()}, sock.path().string());
  ASSERT_TRUE(sock.wait_for("READY=1", 60s)) << d.err();
  namespace ipc = softgrasp::ipc;
  const ipc::ReaderOptions options(ipc::segment_name(unique_cell_name(dir), "gripper_command"));
  const auto first_command = [&](ipc::RingReader<ipc::GripperCommand>& driver) {
    ipc::GripperCommand c;
    for (int i = 0; i < 500; ++i) {
      if (driver.pop(c).updated) return std::optional<ipc::GripperCommand>(c);
      std::this_thread::sleep_for(2ms);
    }
    return std::optional<ipc::GripperCommand>();
  };
  std::uint64_t last_sequence = 0;
  {
    ipc::RingReader<ipc::GripperCommand> driver(options);
    const auto c = first_command(driver);
    ASSERT_TRUE(c.has_value()) << "no command from the daemon";
    last_sequence = c->sequence;
  }                                    // the driver dies
  std::this_thread::sleep_for(600ms);  // 120 ticks: the 64-command ring fills
  const std::int64_t restarted_ns = softgrasp::ipc::monotonic_now_ns();
  ipc::RingReader<ipc::GripperCommand> restarted(options);
  const auto c = first_command(restarted);
  ASSERT_TRUE(c.has_value()) << "no command after the restart";
  EXPECT_GE(restarted.stats().discarded_on_attach, 60u) << "the ring held no backlog: nothing tested";
  EXPECT_GE(c->time_ns, restarted_ns)
      << "a move queued " << 1e-6 * static_cast<double>(restarted_ns - c->time_ns)
      << " ms before the driver started reached it";
  EXPECT_GT(c->sequence, last_sequence + 64);
  d.signal(SIGTERM);
  EXPECT_EQ(d.wait(15s), 0) << d.err();
}

TEST(SoftgraspdCli, UsageErrorAndHelp) {
  TempDir dir;
  Daemon no_config(dir, {"--check-config"});
  EXPECT_EQ(no_config.wait(30s), 64);
  TempDir dir2;
  Daemon help(dir2, {"--help"});
  EXPECT_EQ(help.wait(30s), 0);
  EXPECT_THAT(help.out(), HasSubstr("--config"));
}

TEST(SoftgraspdRun, ReadyAndStatusThenSigtermExitsZero) {
  TempDir dir;
  NotifySocket sock(dir.path() / "notify.sock");
  const fs::path cell = write_cell(dir, "loop_rate_hz: 200\n");
  Daemon d(dir, {"--config", cell.string()}, sock.path().string());
  ASSERT_TRUE(d.started());
  std::vector<std::string> seen;
  ASSERT_TRUE(sock.wait_for("READY=1", 60s, &seen)) << d.err();
  EXPECT_TRUE(sock.wait_for("STATUS=running at 200 Hz", 5s, &seen));
  d.signal(SIGTERM);
  EXPECT_EQ(d.wait(10s), 0) << d.err();
  EXPECT_TRUE(sock.wait_for("STOPPING=1", 1s, &seen));
  EXPECT_THAT(d.err(), HasSubstr("received SIGTERM"));
  EXPECT_THAT(d.err(), HasSubstr("loop statistics at 200 Hz"));
}

TEST(SoftgraspdRun, SigintExitsZero) {
  TempDir dir;
  NotifySocket sock(dir.path() / "notify.sock");
  Daemon d(dir, {"--config", write_cell(dir, "").string()}, sock.path().string());
  ASSERT_TRUE(sock.wait_for("READY=1", 60s)) << d.err();
  d.signal(SIGINT);
  EXPECT_EQ(d.wait(10s), 0) << d.err();
  EXPECT_THAT(d.err(), HasSubstr("received SIGINT"));
}

TEST(SoftgraspdRun, EnforceFailureExitsThreeBeforeReady) {
  // No machine has CPU 1000, so pinning fails whatever the privileges.
  TempDir dir;
  NotifySocket sock(dir.path() / "notify.sock");
  const fs::path cell =
      write_cell_with(dir, {.realtime = "{policy: enforce, cpu: 1000, mlockall: false}", .dds = ""});
  Daemon d(dir, {"--config", cell.string()}, sock.path().string());
  EXPECT_EQ(d.wait(60s), 3) << d.err();
  EXPECT_THAT(d.err(), HasSubstr("realtime (policy enforce): cpu affinity 1000 failed"));
  EXPECT_FALSE(sock.wait_for("READY=1", 200ms));
}

TEST(SoftgraspdRun, DurationStopsByItself) {
  TempDir dir;
  Daemon d(dir, {"--config", write_cell(dir, "loop_rate_hz: 100\n").string(), "--duration", "0.5"});
  EXPECT_EQ(d.wait(60s), 0) << d.err();
  EXPECT_THAT(d.err(), HasSubstr("loop ended after 50 ticks"));
  EXPECT_THAT(d.err(), HasSubstr("50 ticks"));
}

TEST(SoftgraspdRun, WithoutNotifySocketRunsToo) {
  TempDir dir;
  Daemon d(dir, {"--config", write_cell(dir, "").string(), "--duration", "0.2", "--log-level", "debug"});
  EXPECT_EQ(d.wait(60s), 0) << d.err();
  EXPECT_THAT(d.err(), HasSubstr("NOTIFY_SOCKET not set"));
}

}  // namespace
