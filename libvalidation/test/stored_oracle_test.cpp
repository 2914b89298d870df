// Reading a benchmark's oracle back (stored_oracle.hpp, bench --oracle-from):
// the stop recovered from a history, a round trip through the CSVs that
// gives the same trials, and the mismatches it must refuse.

#include "softgrasp/validation/stored_oracle.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "softgrasp/core/error.hpp"
#include "softgrasp/test_support/forced_targets.hpp"

namespace softgrasp::validation {
namespace {

TEST(StoredOracle, StopIsRecoveredByTheLoopsRule) {
  sim::ClosedLoopOptions loop;  // window 5, tolerance 1e-3, converged e_s 1e-10, 100 steps
  const int nf = 10;
  EXPECT_EQ(stored_stop({1e-3, 1e-5, 5e-10}, nf, loop, "h"), sim::LoopStop::kConverged);
  EXPECT_EQ(stored_stop({1e-3, 1e-4, 1e-4, 1e-4, 1e-4, 1e-4, 1e-4}, nf, loop, "h"), sim::LoopStop::kStalled);
  // Ends while still improving: the run failed (world or controller).
  EXPECT_EQ(stored_stop({1e-3, 5e-4, 2e-4}, nf, loop, "h"), sim::LoopStop::kWorldFailed);
  std::vector<double> long_run;
  for (int k = 0; k <= 100; ++k) long_run.push_back(1e-3 * std::pow(0.9, k));
  EXPECT_EQ(stored_stop(long_run, nf, loop, "h"), sim::LoopStop::kMaxSteps);
  // Rounding to the file's 7 digits: a stall test the run passed by a hair
  // (improvement 0.0999 99 % vs the 0.1 % tolerance: trial 47 of the
  // liver dual-arm run stored in docs/bench/planner/session3/) is not taken as another loop's stop.
  {
    std::vector<double> h{1.0, 0.5, 0.4, 0.3, 0.2, 0.1};
    const double before = 0.1;
    for (int k = 0; k < 5; ++k) h.push_back(before * (1.0 - 0.0009999845 * (k == 4 ? 1.0 : 0.2 * k)));
    h.push_back(h.back() * (1.0 - 1e-5));
    EXPECT_NO_THROW((void)stored_stop(h, 1, sim::ClosedLoopOptions{}, "h"));
  }
  // The rule fires before the end: another loop made it.
  EXPECT_THROW((void)stored_stop({1e-3, 5e-10, 1e-10}, nf, loop, "h"), core::InputError);
  loop.max_steps = 50;
  EXPECT_THROW((void)stored_stop(long_run, nf, loop, "h"), core::InputError);
}

class StoredOracleRoundTrip : public ::testing::Test {
 protected:
  static fem::Scene scene() {
    fem::Scene s = test_support::liver_scene();
    s.candidate_nodes.resize(4);
    return s;
  }
  static BenchOptions options() {
    BenchOptions o;
    o.arms = 2;
    o.trials = 2;
    o.seed = 5;
    o.loop.max_steps = 30;
    return o;
  }
  static std::filesystem::path write(const BenchRun& run, const std::string& name) {
    const std::filesystem::path dir = std::filesystem::path(::testing::TempDir()) / name;
    std::filesystem::create_directories(dir);
    std::ofstream csv(dir / (run.label() + ".csv"));
    write_bench_csv(csv, run);
    std::ofstream histories(dir / (run.label() + "_histories.csv"));
    write_history_csv(histories, run);
    return dir;
  }
};

TEST_F(StoredOracleRoundTrip, GivesTheSameTrialsAsRunningTheOracle) {
  const fem::Scene s = scene();
  BenchOptions o = options();
  const BenchRun ran = run_planner_bench(s, o);
  o.oracle_from = write(ran, "stored_oracle_same");
  const BenchRun read = run_planner_bench(s, o);
  ASSERT_EQ(read.trials.size(), ran.trials.size());
  for (std::size_t i = 0; i < ran.trials.size(); ++i) {
    const BenchTrial& a = ran.trials[i];
    const BenchTrial& b = read.trials[i];
    EXPECT_EQ(b.oracle_best, a.oracle_best);
    EXPECT_EQ(b.planner_choice, a.planner_choice);
    EXPECT_EQ(b.secant_choice, a.secant_choice);
    EXPECT_EQ(b.refined_choice, a.refined_choice);
    EXPECT_EQ(b.planner_oracle_rank, a.planner_oracle_rank);
    EXPECT_NEAR(b.oracle_ms, a.oracle_ms, 0.05 + 1e-3 * a.oracle_ms);  // written with one decimal
    ASSERT_EQ(b.oracle.size(), a.oracle.size());
    for (std::size_t k = 0; k < a.oracle.size(); ++k) {
      EXPECT_EQ(b.oracle[k].candidates, a.oracle[k].candidates);
      EXPECT_EQ(b.oracle[k].ok, a.oracle[k].ok);
      EXPECT_EQ(b.oracle[k].steps, a.oracle[k].steps);
      EXPECT_NEAR(b.oracle[k].terminal_error, a.oracle[k].terminal_error, 1e-6 * a.oracle[k].terminal_error);
      if (a.oracle[k].ok) {
        EXPECT_EQ(b.oracle[k].stop, a.oracle[k].stop);
      }
    }
  }
  const BenchSummary sa = summarize(ran), sb = summarize(read);
  EXPECT_EQ(sb.planner_oracle_agreement, sa.planner_oracle_agreement);
  EXPECT_EQ(sb.secant_oracle_agreement, sa.secant_oracle_agreement);
  EXPECT_NEAR(sb.reduction_over_distance, sa.reduction_over_distance, 1e-6);
}

TEST_F(StoredOracleRoundTrip, RefusesOtherLoopOptionsAnotherSeedAndAMissingRun) {
  const fem::Scene s = scene();
  BenchOptions o = options();
  const std::filesystem::path dir = write(run_planner_bench(s, o), "stored_oracle_refuse");
  BenchOptions other = o;
  other.oracle_from = dir;
  other.loop.max_steps = 2;  // every stored run that took more steps no longer fits
  EXPECT_THROW((void)run_planner_bench(s, other), core::InputError);
  const StoredOracle stored = load_stored_oracle(dir, "liver_2arm_libfem");
  double ms = 0.0;
  EXPECT_THROW((void)stored_entries(stored, s, 0, 2, 75, "not-the-forced-pair", o.loop, false, ms),
               core::InputError);
  EXPECT_THROW((void)stored_entries(stored, s, 7, 2, 75, "", o.loop, false, ms),
               core::InputError);                                                       // no trial 7
  EXPECT_THROW((void)load_stored_oracle(dir, "tissue_2arm_libfem"), core::InputError);  // no such files
}

}  // namespace
}  // namespace softgrasp::validation
