// The cell config loader: a good config, defaults, and one error per bad
// field, each naming the file, the key path and what was expected.

#include "softgrasp/config/cell_config_loader.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "softgrasp/core/error.hpp"
#include "softgrasp/test_support/test_files.hpp"

namespace softgrasp::config {
namespace {

using ::testing::HasSubstr;

class CellConfigTest : public ::testing::Test {
 protected:
  CellConfigTest() {
    dir_.write("scenes/organ.yaml", "mesh: organ.msh\n");  // only its existence is checked here
    dir_.write("dds/loopback.xml", "<CycloneDDS/>\n");
  }
  [[nodiscard]] std::filesystem::path cell_path() const { return dir_.path() / "cells" / "cell.yaml"; }
  config::CellConfig parse(const std::string& yaml) const { return parse_cell_config(yaml, cell_path()); }
  /// The core::InputError message for `yaml` (fails the test if none is thrown).
  std::string error_of(const std::string& yaml) const {
    try {
      (void)parse(yaml);
    } catch (const core::InputError& e) {
      return e.what();
    }
    ADD_FAILURE() << "no core::InputError for:\n" << yaml;
    return {};
  }

  test_support::TempDir dir_;
};

constexpr const char* kScene = "scene: ../scenes/organ.yaml\n";

TEST_F(CellConfigTest, GoodConfigIsReadCompletely) {
  const auto c = parse(std::string(kScene) + R"(
name: bench_cell
description: a test cell
loop_rate_hz: 1000
mesh_origin_in_cell_m: [0.4, -0.1, 0.05]
channels:
  key_points: kp
  cloud: cl
  arm_state: [arm0_state, arm1_state]
  gripper_command: [arm0_cmd, arm1_cmd]
  shm_group: softgrasp
safety:
  max_gripper_speed_m_s: 0.02
  max_step_m: 0.0001
  max_displacement_m: 0.04
  workspace_min_m: [-0.5, -0.4, 0.0]
  workspace_max_m: [0.5, 0.4, 0.3]
  max_grasp_force_n: 3.5
  observation_timeout_s: 0.2
  arm_state_timeout_s: 0.03
  max_consecutive_overruns: 4
control:
  convergence_tolerance_m: 0.002
  stall_window_s: 3
  stall_min_decrease: 0.05
  approach_speed_m_s: 0.01
  default_method: sparse
  linearisation: secant
realtime:
  policy: enforce
  priority: 70
  cpu: 1
  mlockall: false
  factorization_priority: 30
  spin_before_release_us: 150
dds:
  config_file: ../dds/loopback.xml
  domain_id: 7
  topic_prefix: cell_a/softgrasp
  stats_period_s: 0.5
)");
  EXPECT_EQ(c.name, "bench_cell");
  EXPECT_EQ(c.description, "a test cell");
  EXPECT_EQ(c.source_file, cell_path().string());
  EXPECT_EQ(c.scene_file, (dir_.path() / "scenes/organ.yaml").lexically_normal().string());
  EXPECT_DOUBLE_EQ(c.loop_rate_hz, 1000.0);
  EXPECT_EQ(c.channels.key_points, "kp");
  EXPECT_EQ(c.channels.cloud, "cl");
  EXPECT_EQ(c.channels.arm_state, (std::vector<std::string>{"arm0_state", "arm1_state"}));
  EXPECT_EQ(c.channels.gripper_command, (std::vector<std::string>{"arm0_cmd", "arm1_cmd"}));
  EXPECT_EQ(c.channels.shm_group, "softgrasp");
  EXPECT_DOUBLE_EQ(c.safety.max_gripper_speed_m_s, 0.02);
  EXPECT_DOUBLE_EQ(c.safety.max_step_m, 0.0001);
  EXPECT_DOUBLE_EQ(c.safety.max_displacement_m, 0.04);
  EXPECT_DOUBLE_EQ(c.safety.workspace_min_m[1], -0.4);
  EXPECT_DOUBLE_EQ(c.safety.workspace_max_m[2], 0.3);
  EXPECT_DOUBLE_EQ(c.safety.max_grasp_force_n, 3.5);
  EXPECT_DOUBLE_EQ(c.safety.observation_timeout_s, 0.2);
  EXPECT_DOUBLE_EQ(c.safety.arm_state_timeout_s, 0.03);
  EXPECT_EQ(c.safety.max_consecutive_overruns, 4u);
  EXPECT_DOUBLE_EQ(c.control.convergence_tolerance_m, 0.002);
  EXPECT_DOUBLE_EQ(c.control.stall_window_s, 3.0);
  EXPECT_DOUBLE_EQ(c.control.stall_min_decrease, 0.05);
  EXPECT_DOUBLE_EQ(c.control.approach_speed_m_s, 0.01);
  EXPECT_EQ(c.control.default_method, planner::GraspMethod::kSparse);
  EXPECT_EQ(c.control.linearisation, planner::Linearisation::kSecant);
  EXPECT_EQ(c.realtime.policy, rt::RealtimePolicy::kEnforce);
  EXPECT_EQ(c.realtime.priority, 70);
  EXPECT_EQ(c.realtime.cpu, 1);
  EXPECT_FALSE(c.realtime.mlockall);
  EXPECT_EQ(c.realtime.factorization_priority, 30);
  EXPECT_EQ(c.realtime.spin_before_release_us, 150);
  EXPECT_DOUBLE_EQ(c.mesh_origin_in_cell_m[0], 0.4);
  EXPECT_DOUBLE_EQ(c.mesh_origin_in_cell_m[1], -0.1);
  EXPECT_DOUBLE_EQ(c.mesh_origin_in_cell_m[2], 0.05);
  EXPECT_EQ(c.dds.config_file, (dir_.path() / "dds/loopback.xml").lexically_normal().string());
  EXPECT_EQ(c.dds.domain_id, 7u);
  EXPECT_EQ(c.dds.topic_prefix, "cell_a/softgrasp");
  EXPECT_DOUBLE_EQ(c.dds.stats_period_s, 0.5);
}

TEST_F(CellConfigTest, MissingKeysTakeTheDefaults) {
  const auto c = parse(kScene);
  const config::CellConfig d;
  EXPECT_EQ(c.name, "cell");  // the file's stem
  EXPECT_DOUBLE_EQ(c.loop_rate_hz, d.loop_rate_hz);
  EXPECT_EQ(c.channels.arm_state, d.channels.arm_state);
  EXPECT_EQ(c.realtime.policy, d.realtime.policy);
  EXPECT_EQ(c.realtime.priority, d.realtime.priority);
  EXPECT_EQ(c.realtime.cpu, d.realtime.cpu);
  EXPECT_EQ(c.realtime.spin_before_release_us, 0);
  EXPECT_EQ(c.dds.config_file, "");
  EXPECT_EQ(c.dds.topic_prefix, d.dds.topic_prefix);
  EXPECT_DOUBLE_EQ(c.safety.max_grasp_force_n, d.safety.max_grasp_force_n);
}

TEST_F(CellConfigTest, ASingleChannelNameIsAOneArmList) {
  const auto c = parse(std::string(kScene) + "channels: {arm_state: a0, gripper_command: c0}\n");
  EXPECT_EQ(c.channels.arm_state, std::vector<std::string>{"a0"});
  EXPECT_EQ(c.channels.gripper_command, std::vector<std::string>{"c0"});
}

struct BadCase {
  const char* name;
  std::string yaml;
  const char* key;          ///< the key path the message must name
  const char* expected;     ///< a fragment of "what was expected"
  bool standalone = false;  ///< the whole file (else appended to a valid `scene:` line)
};

class BadCellConfig : public CellConfigTest, public ::testing::WithParamInterface<BadCase> {};

TEST_P(BadCellConfig, NamesFileKeyAndExpectation) {
  const BadCase& bad = GetParam();
  const std::string message = error_of(bad.standalone ? bad.yaml : std::string(kScene) + bad.yaml);
  EXPECT_THAT(message, HasSubstr(cell_path().string() + ": "));
  EXPECT_THAT(message, HasSubstr(std::string(bad.key) + ": "));
  EXPECT_THAT(message, HasSubstr(bad.expected));
}

INSTANTIATE_TEST_SUITE_P(
    EachField, BadCellConfig,
    ::testing::Values(
        BadCase{"policy", "realtime: {policy: fast}\n", "realtime.policy",
                "expected enforce or best_effort, got 'fast'"},
        BadCase{"priority_high", "realtime: {priority: 120}\n", "realtime.priority", "an integer in [1, 99]"},
        BadCase{"priority_text", "realtime: {priority: high}\n", "realtime.priority", "got 'high'"},
        BadCase{"cpu", "realtime: {cpu: -2}\n", "realtime.cpu", "an integer in [-1, 1023]"},
        BadCase{"mlockall", "realtime: {mlockall: maybe}\n", "realtime.mlockall", "expected true or false"},
        BadCase{"factorization_above_loop", "realtime: {priority: 50, factorization_priority: 60}\n",
                "realtime.factorization_priority", "below the loop's"},
        BadCase{"mesh_origin", "mesh_origin_in_cell_m: [0.1, 0.2]\n", "mesh_origin_in_cell_m",
                "expected 3 numbers [x, y, z] (m)"},
        BadCase{"spin_negative", "realtime: {spin_before_release_us: -1}\n",
                "realtime.spin_before_release_us", "an integer in [0, 1000000]"},
        BadCase{"spin_half_period", "loop_rate_hz: 1000\nrealtime: {spin_before_release_us: 500}\n",
                "realtime.spin_before_release_us", "less than half the loop period (500 us"},
        BadCase{"realtime_unknown", "realtime: {polcy: enforce}\n", "realtime.polcy",
                "did you mean 'policy'"},
        BadCase{"top_unknown", "loop_rate: 500\n", "loop_rate", "unknown key"},
        BadCase{"duplicate", "loop_rate_hz: 500\nloop_rate_hz: 400\n", "loop_rate_hz", "duplicate key"},
        BadCase{"rate_zero", "loop_rate_hz: 0\n", "loop_rate_hz", "expected a number in [1, 10000] Hz"},
        BadCase{"rate_text", "loop_rate_hz: fast\n", "loop_rate_hz", "expected a finite number"},
        BadCase{"scene_missing_key", "name: x\n", "scene", "missing", true},
        BadCase{"scene_not_found", "scene: nowhere.yaml\n", "scene",
                "scene file 'nowhere.yaml': no such file", true},
        BadCase{"scene_is_directory", "scene: /\n", "scene", "scene file '/': it is a directory", true},
        BadCase{"scene_raw_bytes", "scene: \"liver\\x1b\\x7f.yaml\"\n", "scene",
                "scene file 'liver\\x1b\\x7f.yaml': no such file", true},
        BadCase{"scene_list", "scene: [a, b]\n", "scene", "expected scene file", true},
        BadCase{"channels_not_map", "channels: 3\n", "channels", "expected a mapping"},
        BadCase{"channels_empty_name", "channels: {key_points: ''}\n", "channels.key_points",
                "a channel name"},
        BadCase{"channels_too_many", "channels: {arm_state: [a, b, c], gripper_command: [x, y, z]}\n",
                "channels.arm_state", "1 to 2 channel names"},
        BadCase{"channels_mismatch", "channels: {arm_state: [a, b]}\n", "channels.gripper_command",
                "one gripper command channel per arm state channel"},
        BadCase{"speed", "safety: {max_gripper_speed_m_s: -1}\n", "safety.max_gripper_speed_m_s",
                "in [0.0001, 1] m/s"},
        BadCase{"step", "safety: {max_step_m: -0.1}\n", "safety.max_step_m", "in [0, 0.01] m"},
        BadCase{"displacement", "safety: {max_displacement_m: 0}\n", "safety.max_displacement_m",
                "in [0.0001, 0.5] m"},
        BadCase{"workspace_len", "safety: {workspace_min_m: [0, 0]}\n", "safety.workspace_min_m",
                "3 numbers"},
        BadCase{"workspace_item", "safety: {workspace_max_m: [1, x, 1]}\n", "safety.workspace_max_m[1]",
                "finite number"},
        BadCase{"workspace_order", "safety: {workspace_min_m: [0, 0, 0], workspace_max_m: [1, 1, 0]}\n",
                "safety.workspace_max_m", "axis z"},
        BadCase{"force", "safety: {max_grasp_force_n: 0}\n", "safety.max_grasp_force_n", "in [0.001, 100] N"},
        BadCase{"obs_timeout", "safety: {observation_timeout_s: -1}\n", "safety.observation_timeout_s",
                "in [0.001, 10] s"},
        BadCase{"arm_timeout", "safety: {arm_state_timeout_s: 0}\n", "safety.arm_state_timeout_s",
                "in [0.001, 10] s"},
        BadCase{"overruns", "safety: {max_consecutive_overruns: 0}\n", "safety.max_consecutive_overruns",
                "an integer in [1, 1000000]"},
        BadCase{"overruns_fraction", "safety: {max_consecutive_overruns: 2.5}\n",
                "safety.max_consecutive_overruns", "got '2.5'"},
        BadCase{"safety_unknown", "safety: {max_speed: 1}\n", "safety.max_speed", "unknown key"},
        BadCase{"tolerance", "control: {convergence_tolerance_m: 0}\n", "control.convergence_tolerance_m",
                "in [1e-06, 0.1] m"},
        BadCase{"stall_window", "control: {stall_window_s: -2}\n", "control.stall_window_s",
                "in [0.1, 600] s"},
        BadCase{"stall_decrease", "control: {stall_min_decrease: 1.5}\n", "control.stall_min_decrease",
                "[0, 1)"},
        BadCase{"approach", "control: {approach_speed_m_s: 0}\n", "control.approach_speed_m_s",
                "in [0.0001, 1] m/s"},
        BadCase{"method", "control: {default_method: best}\n", "control.default_method",
                "expected auto, exact, sparse, paper or distance, got 'best'"},
        BadCase{"linearisation", "control: {linearisation: tangent}\n", "control.linearisation",
                "expected rest or secant, got 'tangent'"},
        BadCase{"dds_file", "dds: {config_file: nope.xml}\n", "dds.config_file", "'nope.xml': no such file"},
        BadCase{"dds_domain", "dds: {domain_id: 300}\n", "dds.domain_id", "an integer in [0, 230]"},
        BadCase{"dds_prefix", "dds: {topic_prefix: 'a b'}\n", "dds.topic_prefix", "letters, digits"},
        // Implausible values: each number has a range (a timeout of 1e300 s
        // overflows the ns clocks, a stats period of 1e-300 s hangs Cyclone).
        BadCase{"obs_timeout_huge", "safety: {observation_timeout_s: 1e300}\n",
                "safety.observation_timeout_s", "in [0.001, 10] s, got 1e+300"},
        BadCase{"arm_timeout_tiny", "safety: {arm_state_timeout_s: 1e-300}\n", "safety.arm_state_timeout_s",
                "in [0.001, 10] s"},
        BadCase{"origin_huge", "mesh_origin_in_cell_m: [0, 1e308, 0]\n", "mesh_origin_in_cell_m[1]",
                "in [-10, 10] m"},
        BadCase{"workspace_huge", "safety: {workspace_max_m: [1, 1, 1e9]}\n", "safety.workspace_max_m[2]",
                "in [-10, 10] m"},
        BadCase{"rate_tiny", "loop_rate_hz: 1e-12\n", "loop_rate_hz", "in [1, 10000] Hz"},
        BadCase{"speed_huge", "safety: {max_gripper_speed_m_s: 1e6}\n", "safety.max_gripper_speed_m_s",
                "in [0.0001, 1] m/s"},
        BadCase{"step_huge", "safety: {max_step_m: 5}\n", "safety.max_step_m", "in [0, 0.01] m"},
        BadCase{"force_huge", "safety: {max_grasp_force_n: 1e12}\n", "safety.max_grasp_force_n",
                "in [0.001, 100] N"},
        BadCase{"tolerance_tiny", "control: {convergence_tolerance_m: 1e-300}\n",
                "control.convergence_tolerance_m", "in [1e-06, 0.1] m"},
        BadCase{"stall_window_huge", "control: {stall_window_s: 1e300}\n", "control.stall_window_s",
                "in [0.1, 600] s"},
        BadCase{"approach_tiny", "control: {approach_speed_m_s: 1e-300}\n", "control.approach_speed_m_s",
                "in [0.0001, 1] m/s"},
        BadCase{"dds_period_tiny", "dds: {stats_period_s: 1e-300}\n", "dds.stats_period_s",
                "in [0.01, 3600] s"},
        BadCase{"dds_period_huge", "dds: {stats_period_s: 1e300}\n", "dds.stats_period_s",
                "in [0.01, 3600] s"},
        // Topic prefixes DDS (or a peer) would refuse.
        BadCase{"dds_prefix_double_slash", "dds: {topic_prefix: 'a//b'}\n", "dds.topic_prefix",
                "never two in a row"},
        BadCase{"dds_prefix_slash_only", "dds: {topic_prefix: '//'}\n", "dds.topic_prefix", "got '//'"},
        BadCase{"dds_prefix_leading_slash", "dds: {topic_prefix: /cell}\n", "dds.topic_prefix",
                "not first or last"},
        BadCase{"dds_prefix_digit", "dds: {topic_prefix: 1cell}\n", "dds.topic_prefix",
                "not starting with a digit"},
        BadCase{"dds_prefix_long", "dds: {topic_prefix: " + std::string(5000, 'a') + "}\n",
                "dds.topic_prefix", "at most 200 characters, got 'aaaa"},
        // Channel names: what the daemon opens as /dev/shm/softgrasp.<cell>.<channel>.
        BadCase{"channel_slash", "channels: {key_points: a/b}\n", "channels.key_points", "[A-Za-z0-9_-]"},
        BadCase{"channel_dotdot", "channels: {arm_state: ../..}\n", "channels.arm_state[0]", "got '../..'"},
        BadCase{"channel_cloud", "channels: {cloud: 'x y'}\n", "channels.cloud", "got 'x y'"},
        BadCase{"channel_too_long", "channels: {gripper_command: " + std::string(300, 'c') + "}\n",
                "channels.gripper_command[0]", "fits the shm name limit"},
        BadCase{"channel_duplicate", "channels: {key_points: a, cloud: a}\n", "channels.cloud",
                "which channels.key_points uses too"},
        BadCase{"channel_duplicate_arm", "channels: {arm_state: [s, c], gripper_command: [c, d]}\n",
                "channels.gripper_command[0]", "which channels.arm_state[1] uses too"},
        BadCase{"cell_name", "name: 'my cell'\n", "name", "expected a cell name of [A-Za-z0-9_-]"},
        BadCase{"dds_period", "dds: {stats_period_s: 0}\n", "dds.stats_period_s", "in [0.01, 3600] s"},
        BadCase{"dds_prefix_raw_bytes", "dds: {topic_prefix: \"cell\\x7fa\"}\n", "dds.topic_prefix",
                "got 'cell\\x7fa'"},
        BadCase{"dds_unknown", "dds: {domain: 1}\n", "dds.domain", "did you mean 'domain_id'"},
        BadCase{"not_yaml", "realtime: {policy: [\n", "(yaml)", "not valid YAML"},
        BadCase{"top_not_map", "scene: x\n- a\n", "(yaml)", "not valid YAML"}),
    [](const ::testing::TestParamInfo<BadCase>& param_info) { return std::string(param_info.param.name); });

TEST_F(CellConfigTest, ErrorsCarryTheLineNumber) {
  const std::string message = error_of(std::string(kScene) + "realtime:\n  policy: fast\n");
  EXPECT_THAT(message, HasSubstr("(line 3)"));
}

TEST_F(CellConfigTest, EmptyFileIsAnError) { EXPECT_THAT(error_of(""), HasSubstr("empty file")); }

TEST(CellConfigFile, MissingFileNamesIt) {
  try {
    (void)load_cell_config("/nonexistent/cell.yaml");
    FAIL() << "expected core::InputError";
  } catch (const core::InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("/nonexistent/cell.yaml: cannot open cell config: no such file"));
  }
}

// Every shipped cell (the development cell and the production example)
// loads; the production one has the tight limits and enforces realtime.
TEST(CellConfigFile, ShippedCellsLoad) {
  const auto dev = load_cell_config(SOFTGRASP_SOURCE_DIR "/config/cells/mock_liver.yaml");
  EXPECT_DOUBLE_EQ(dev.safety.arm_state_timeout_s, 0.3);
  EXPECT_DOUBLE_EQ(dev.safety.observation_timeout_s, 0.3);
  const auto prod = load_cell_config(SOFTGRASP_SOURCE_DIR "/config/cells/production_example.yaml");
  EXPECT_EQ(prod.realtime.policy, rt::RealtimePolicy::kEnforce);
  EXPECT_LT(prod.safety.arm_state_timeout_s, dev.safety.arm_state_timeout_s);
  EXPECT_LT(prod.safety.observation_timeout_s, dev.safety.observation_timeout_s);
  EXPECT_THAT(prod.dds.config_file, HasSubstr("config/dds/cell-production.xml"));
}

TEST(CellConfigFile, ShippedMockCellLoads) {
  const auto c = load_cell_config(SOFTGRASP_SOURCE_DIR "/config/cells/mock_liver.yaml");
  EXPECT_EQ(c.name, "mock_liver");
  EXPECT_EQ(c.realtime.policy, rt::RealtimePolicy::kBestEffort);
  EXPECT_THAT(c.scene_file, HasSubstr("config/scenes/liver.yaml"));
  EXPECT_THAT(c.dds.config_file, HasSubstr("config/dds/loopback.xml"));
}

}  // namespace
}  // namespace softgrasp::config
