// Participant setup: the loopback config works and stays on 127.0.0.1;
// a missing or invalid config is a clear core::InputError.

#include "softgrasp/dds/participant.hpp"

#include <dds/dds.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <regex>
#include <sstream>
#include <string>

#include "softgrasp/core/error.hpp"
#include "softgrasp/dds/endpoint.hpp"
#include "softgrasp/dds/errors.hpp"
#include "support/dds_test_helpers.hpp"

namespace softgrasp::dds {
namespace {

using ::testing::HasSubstr;
using namespace std::chrono_literals;

std::filesystem::path temp_file(const std::string& name, const std::string& contents) {
  const auto path = std::filesystem::temp_directory_path() / (std::to_string(::getpid()) + "_" + name);
  std::ofstream(path) << contents;
  return path;
}

std::string read_all(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(Participant, LoopbackConfigCreatesAParticipant) {
  Participant p({test::loopback_config(), 0});
  EXPECT_GT(p.handle(), 0);
  EXPECT_THAT(p.config_source(), HasSubstr("loopback.xml"));
  // A second one in the same process shares the domain's configuration.
  Participant q({test::loopback_config(), 0});
  EXPECT_GT(q.handle(), 0);
}

TEST(Participant, MissingConfigFileNamesTheFile) {
  try {
    Participant p({"/nonexistent/dir/cyclone.xml", 3});
    FAIL() << "expected core::InputError";
  } catch (const core::InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("/nonexistent/dir/cyclone.xml"));
    EXPECT_THAT(e.what(), HasSubstr("no such file"));
  }
}

TEST(Participant, ADirectoryOrFifoAsConfigFileIsNamedAsSuch) {
  const auto dir = std::filesystem::temp_directory_path() / (std::to_string(::getpid()) + "_cyclone_dir.xml");
  std::filesystem::create_directories(dir);
  const auto fifo =
      std::filesystem::temp_directory_path() / (std::to_string(::getpid()) + "_cyclone_fifo.xml");
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  for (const auto& [path, why] : {std::pair{dir, "it is a directory"}, std::pair{fifo, "it is a FIFO"}}) {
    try {
      Participant p({path.string(), 3});
      ADD_FAILURE() << "expected core::InputError for " << path;
    } catch (const core::InputError& e) {
      EXPECT_THAT(e.what(), HasSubstr(path.string()));
      EXPECT_THAT(e.what(), HasSubstr(why));
    }
  }
  std::filesystem::remove(dir);
  std::filesystem::remove(fifo);
}

TEST(Participant, TooFewFileDescriptorsIsASystemFailureNotABadConfig) {
  rlimit saved{};
  ASSERT_EQ(::getrlimit(RLIMIT_NOFILE, &saved), 0);
  std::size_t open = 0;
  for (const auto& entry : std::filesystem::directory_iterator("/proc/self/fd")) {
    (void)entry;
    ++open;
  }
  rlimit low = saved;
  low.rlim_cur = open + 8;
  ASSERT_EQ(::setrlimit(RLIMIT_NOFILE, &low), 0);
  bool system_error = false;
  std::string what;
  try {
    Participant p({test::loopback_config(), 6});
  } catch (const core::SystemError& e) {
    system_error = true;
    what = e.what();
  } catch (const std::exception& e) {
    what = e.what();
  }
  bool check_system_error = false;
  try {
    check_configuration({test::loopback_config(), 6});
  } catch (const core::SystemError& e) {
    check_system_error = std::string_view(e.what()).find("file descriptors free") != std::string_view::npos;
  } catch (const std::exception& e) {
    what += std::string(" / check_configuration: ") + e.what();
  }
  ASSERT_EQ(::setrlimit(RLIMIT_NOFILE, &saved), 0);
  EXPECT_TRUE(system_error) << what;
  EXPECT_TRUE(check_system_error) << what;
  EXPECT_THAT(what, HasSubstr("file descriptors free"));
}

TEST(Participant, InvalidConfigFileIsRejectedWithTheFileName) {
  const auto bad = temp_file("bad_cyclone.xml",
                             "<CycloneDDS><Domain><NoSuchElement>1</NoSuchElement></Domain></CycloneDDS>");
  try {
    Participant p({bad.string(), 4});
    FAIL() << "expected core::InputError";
  } catch (const core::InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr(bad.string()));
    EXPECT_THAT(e.what(), HasSubstr("rejected"));
  }
  std::filesystem::remove(bad);
}

TEST(Participant, MissingFileInCycloneUriIsReported) {
  const char* saved = std::getenv("CYCLONEDDS_URI");
  const std::string keep = saved != nullptr ? saved : "";
  ::setenv("CYCLONEDDS_URI", "file:///nonexistent/uri.xml", 1);
  EXPECT_THROW(Participant p({"", 5}), core::InputError);
  if (saved != nullptr) {
    ::setenv("CYCLONEDDS_URI", keep.c_str(), 1);
  } else {
    ::unsetenv("CYCLONEDDS_URI");
  }
}

TEST(Participant, CtestRunsWithTheLoopbackConfig) {
  // cmake/SoftgraspCompilerSettings.cmake sets it for every test.
  const char* uri = std::getenv("CYCLONEDDS_URI");
  if (uri == nullptr) GTEST_SKIP() << "not run by ctest";
  EXPECT_THAT(uri, HasSubstr("config/dds/loopback.xml"));
}

TEST(Participant, SetupErrorsNameTheTopic) {
  Participant p({test::loopback_config(), 0});
  // '*' is not allowed in a topic name.
  try {
    Writer<CommandTopic> w(p, "bad*prefix");
    FAIL() << "expected DdsError";
  } catch (const DdsError& e) {
    EXPECT_THAT(e.what(), HasSubstr("bad*prefix/command"));
    EXPECT_THAT(e.what(), HasSubstr("dds_create_topic"));
    EXPECT_LT(e.code(), 0);
  }
}

// --check-config's DDS check: Cyclone parses the file and sets the domain
// up (no participant, so nothing is sent); what it refuses is an
// InputError naming the file, and a good file can be checked again and
// then used.
TEST(Participant, CheckConfigurationRejectsWhatCycloneRefuses) {
  const auto dir = std::filesystem::temp_directory_path() / ("cdds_check_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto bad = dir / "bad.xml";
  std::ofstream(bad) << "<CycloneDDS><Domain><Bogus>1</Bogus></Domain></CycloneDDS>\n";
  const auto garbage = dir / "garbage.xml";
  std::ofstream(garbage) << "not xml <<\n";
  for (const auto& file : {bad, garbage}) {
    try {
      check_configuration(ParticipantSettings{file.string(), 19});
      ADD_FAILURE() << "no InputError for " << file;
    } catch (const core::InputError& e) {
      EXPECT_THAT(e.what(), HasSubstr(file.string() + ": Cyclone DDS rejected the configuration"));
    }
  }
  EXPECT_THROW(check_configuration(ParticipantSettings{(dir / "none.xml").string(), 19}), core::InputError);
  check_configuration(ParticipantSettings{test::loopback_config(), 19});
  check_configuration(ParticipantSettings{test::loopback_config(), 19});
  const Participant p(ParticipantSettings{test::loopback_config(), 19});
  EXPECT_GT(p.handle(), 0);
  std::filesystem::remove_all(dir);
}

// The loopback config only ever selects 127.0.0.1: Cyclone's own trace
// lists the selected interface, our address and the unicast peers; and no
// UDP socket of ours is bound to a non-loopback address. (Cyclone 0.10
// binds its receive sockets to the wildcard address; docs/topics.md.)
TEST(Participant, LoopbackConfigStaysOnLoopback) {
  const auto trace =
      std::filesystem::temp_directory_path() / (std::to_string(::getpid()) + "_cdds_trace.log");
  const std::string config = "file://" + test::loopback_config() +
                             ",<Tracing><Verbosity>config</Verbosity><OutputFile>" + trace.string() +
                             "</OutputFile></Tracing>";
  constexpr dds_domainid_t kDomain = 17;  // its own domain: other tests use 0
  const dds_entity_t domain = dds_create_domain(kDomain, config.c_str());
  ASSERT_GT(domain, 0) << retcode_text(domain);
  const dds_entity_t participant = dds_create_participant(kDomain, nullptr, nullptr);
  ASSERT_GT(participant, 0);

  // Sockets of this process right now.
  const std::string cmd = "ss -uanp 2>/dev/null | grep 'pid=" + std::to_string(::getpid()) + ",'";
  std::string sockets;
  if (FILE* f = ::popen(cmd.c_str(), "r"); f != nullptr) {
    char buf[512];
    while (std::fgets(buf, sizeof buf, f) != nullptr) sockets += buf;
    ::pclose(f);
  }
  (void)dds_delete(domain);

  const std::string log = read_all(trace);
  std::filesystem::remove(trace);
  EXPECT_THAT(log, HasSubstr("selected interfaces: lo"));
  EXPECT_THAT(log, HasSubstr("ownip: udp/127.0.0.1"));
  EXPECT_THAT(log, HasSubstr("General/AllowMulticast/#text: false"));
  // Every peer locator is 127.0.0.1.
  const std::regex peers_line("add_peer_addresses: add ([^\n]*)");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(log, m, peers_line));
  const std::string peers = m[1];
  const std::regex any_address("udp/([0-9.]+):");
  int count = 0;
  for (auto it = std::sregex_iterator(peers.begin(), peers.end(), any_address); it != std::sregex_iterator();
       ++it) {
    EXPECT_EQ((*it)[1].str(), "127.0.0.1");
    ++count;
  }
  EXPECT_GE(count, 1);

  if (sockets.empty()) GTEST_SKIP() << "ss not available: socket check skipped";
  std::istringstream lines(sockets);
  std::string line;
  while (std::getline(lines, line)) {
    std::istringstream fields(line);
    std::string state, recvq, sendq, local;
    fields >> state >> recvq >> sendq >> local;
    const std::string address = local.substr(0, local.rfind(':'));
    EXPECT_TRUE(address == "127.0.0.1" || address == "0.0.0.0" || address == "*") << line;
  }
}

}  // namespace
}  // namespace softgrasp::dds
