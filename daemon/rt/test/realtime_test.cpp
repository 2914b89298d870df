// apply_realtime's policy logic against a fake RealtimeSystem.

#include "softgrasp/rt/realtime.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cerrno>
#include <string>
#include <vector>

#include "softgrasp/core/error.hpp"

namespace softgrasp::rt {
namespace {

using rt::RealtimePolicy;
using rt::RealtimeSettings;
using ::testing::HasSubstr;

/// Records the calls; each returns the errno configured for it.
class FakeSystem final : public RealtimeSystem {
 public:
  int fifo_error = 0, other_error = 0, affinity_error = 0, lock_error = 0, stack_error = 0;
  std::vector<std::string> calls;
  int fifo_priority = -1, cpu = -2;

  int set_fifo_scheduler(int priority) override {
    calls.push_back("fifo");
    fifo_priority = priority;
    return fifo_error;
  }
  int set_other_scheduler() override {
    calls.push_back("other");
    return other_error;
  }
  int set_affinity(int c) override {
    calls.push_back("affinity");
    cpu = c;
    return affinity_error;
  }
  int lock_memory() override {
    calls.push_back("mlockall");
    return lock_error;
  }
  int prefault_stack(std::size_t) override {
    calls.push_back("stack");
    return stack_error;
  }
  int set_timer_slack(unsigned long ns) override {
    calls.push_back("slack");
    slack_ns = ns;
    return 0;
  }
  unsigned long slack_ns = 0;
};

RealtimeSettings settings(RealtimePolicy policy, int cpu = 1, bool lock = true) {
  RealtimeSettings s;
  s.policy = policy;
  s.priority = 80;
  s.cpu = cpu;
  s.mlockall = lock;
  return s;
}

TEST(ApplyRealtime, AllStepsSucceed) {
  FakeSystem sys;
  const RealtimeReport r = apply_realtime(settings(RealtimePolicy::kEnforce), sys);
  EXPECT_TRUE(r.all_applied());
  EXPECT_EQ(r.scheduler.outcome, StepOutcome::kApplied);
  EXPECT_EQ(r.affinity.outcome, StepOutcome::kApplied);
  EXPECT_EQ(r.memory_lock.outcome, StepOutcome::kApplied);
  EXPECT_EQ(r.stack.outcome, StepOutcome::kApplied);
  EXPECT_EQ(sys.fifo_priority, 80);
  EXPECT_EQ(sys.cpu, 1);
  // Memory is locked before the stack is touched and before anything else.
  EXPECT_EQ(sys.calls, (std::vector<std::string>{"mlockall", "stack", "affinity", "slack", "fifo"}));
  EXPECT_EQ(sys.slack_ns, kTimerSlackNs);
  EXPECT_EQ(r.timer_slack.outcome, StepOutcome::kApplied);
}

TEST(ApplyRealtime, UnrequestedStepsAreNotAttempted) {
  FakeSystem sys;
  const RealtimeReport r = apply_realtime(settings(RealtimePolicy::kEnforce, -1, false), sys);
  EXPECT_EQ(r.affinity.outcome, StepOutcome::kNotRequested);
  EXPECT_EQ(r.memory_lock.outcome, StepOutcome::kNotRequested);
  EXPECT_EQ(r.stack.outcome, StepOutcome::kNotRequested);
  EXPECT_EQ(sys.calls, (std::vector<std::string>{"slack", "fifo"}));
  EXPECT_THAT(r.summary(), HasSubstr("cpu affinity: not requested"));
}

TEST(ApplyRealtime, EnforceThrowsOnEperm) {
  FakeSystem sys;
  sys.fifo_error = EPERM;
  try {
    (void)apply_realtime(settings(RealtimePolicy::kEnforce), sys);
    FAIL() << "expected RealtimeError";
  } catch (const RealtimeError& e) {
    EXPECT_THAT(e.what(), HasSubstr("SCHED_FIFO priority 80"));
    EXPECT_THAT(e.what(), HasSubstr("Operation not permitted"));
    EXPECT_THAT(e.what(), HasSubstr("enforce"));
  }
}

TEST(ApplyRealtime, EnforceThrowsOnMlockFailureBeforeSchedulingChanges) {
  FakeSystem sys;
  sys.lock_error = ENOMEM;
  EXPECT_THROW((void)apply_realtime(settings(RealtimePolicy::kEnforce), sys), RealtimeError);
  EXPECT_EQ(sys.calls, std::vector<std::string>{"mlockall"});
}

TEST(ApplyRealtime, EnforceThrowsOnAffinityFailure) {
  FakeSystem sys;
  sys.affinity_error = EINVAL;
  EXPECT_THROW((void)apply_realtime(settings(RealtimePolicy::kEnforce), sys), RealtimeError);
}

TEST(ApplyRealtime, BestEffortReportsEachFailureAndContinues) {
  FakeSystem sys;
  sys.fifo_error = EPERM;
  sys.affinity_error = EINVAL;
  const RealtimeReport r = apply_realtime(settings(RealtimePolicy::kBestEffort), sys);
  EXPECT_FALSE(r.all_applied());
  EXPECT_EQ(r.scheduler.outcome, StepOutcome::kFailed);
  EXPECT_EQ(r.scheduler.error, EPERM);
  EXPECT_EQ(r.affinity.outcome, StepOutcome::kFailed);
  EXPECT_EQ(r.affinity.error, EINVAL);
  EXPECT_EQ(r.memory_lock.outcome, StepOutcome::kApplied);
  EXPECT_EQ(r.stack.outcome, StepOutcome::kApplied);
  EXPECT_EQ(sys.calls.size(), 5u);  // every step was still attempted
  EXPECT_THAT(r.summary(), HasSubstr("Operation not permitted (failed)"));
}

TEST(ApplyWorkerPriority, ZeroMeansSchedOther) {
  FakeSystem sys;
  const StepResult s = apply_worker_priority(0, RealtimePolicy::kEnforce, sys);
  EXPECT_EQ(s.outcome, StepOutcome::kApplied);
  EXPECT_EQ(sys.calls, std::vector<std::string>{"other"});
}

TEST(ApplyWorkerPriority, FifoFailureFollowsPolicy) {
  FakeSystem sys;
  sys.fifo_error = EPERM;
  EXPECT_EQ(apply_worker_priority(40, RealtimePolicy::kBestEffort, sys).outcome, StepOutcome::kFailed);
  EXPECT_EQ(sys.fifo_priority, 40);
  EXPECT_THROW((void)apply_worker_priority(40, RealtimePolicy::kEnforce, sys), RealtimeError);
}

TEST(LinuxRealtimeSystem, StackPrefaultAndBadCpu) {
  LinuxRealtimeSystem sys;
  EXPECT_EQ(sys.prefault_stack(kStackPrefaultBytes), 0);
  EXPECT_EQ(sys.set_affinity(-1), EINVAL);
  EXPECT_NE(sys.set_affinity(CPU_SETSIZE - 1), 0);  // no such CPU here
}

}  // namespace
}  // namespace softgrasp::rt
