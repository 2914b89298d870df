// ShutdownSignals: SIGTERM / SIGINT raised at the process arrive on the
// signalfd instead of killing it.

#include "softgrasp/rt/shutdown_signals.hpp"

#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <thread>

namespace softgrasp::rt {
namespace {

using namespace std::chrono_literals;

TEST(ShutdownSignals, SigtermIsReceived) {
  ShutdownSignals signals;
  ASSERT_EQ(kill(getpid(), SIGTERM), 0);
  const auto got = signals.wait_for(2000ms);
  ASSERT_TRUE(got.has_value());
  EXPECT_EQ(*got, SIGTERM);
}

TEST(ShutdownSignals, SigintIsReceived) {
  ShutdownSignals signals;
  ASSERT_EQ(raise(SIGINT), 0);
  const auto got = signals.wait_for(2000ms);
  ASSERT_TRUE(got.has_value());
  EXPECT_EQ(*got, SIGINT);
}

TEST(ShutdownSignals, TimeoutWithoutSignal) {
  ShutdownSignals signals;
  EXPECT_FALSE(signals.wait_for(10ms).has_value());
}

TEST(ShutdownSignals, ThreadsStartedAfterwardInheritTheMask) {
  ShutdownSignals signals;
  std::atomic<bool> blocked{false};
  std::thread worker([&] {
    sigset_t current;
    pthread_sigmask(SIG_BLOCK, nullptr, &current);
    blocked = sigismember(&current, SIGTERM) == 1 && sigismember(&current, SIGINT) == 1;
    kill(getpid(), SIGTERM);  // process-directed: still lands on the fd
  });
  worker.join();
  EXPECT_TRUE(blocked);
  const auto got = signals.wait_for(2000ms);
  ASSERT_TRUE(got.has_value());
  EXPECT_EQ(*got, SIGTERM);
}

// A thread that existed before (as OpenBLAS's workers do, started when
// CHOLMOD's libraries load) blocks neither signal, so the kernel delivers a
// process-directed SIGTERM to it: with the default action that ended the
// process (exit by signal); the handler hands it to wait_for().
TEST(ShutdownSignals, ASignalTakenByAThreadStartedBeforeIsReceived) {
  std::atomic<bool> stop{false};
  std::thread early([&] {
    while (!stop) std::this_thread::sleep_for(1ms);
  });
  {
    ShutdownSignals signals;
    ASSERT_EQ(kill(getpid(), SIGTERM), 0);
    std::this_thread::sleep_for(50ms);  // the early thread takes it while nobody reads the signalfd
    const auto got = signals.wait_for(2000ms);
    ASSERT_TRUE(got.has_value());
    EXPECT_EQ(*got, SIGTERM);
  }
  stop = true;
  early.join();
}

TEST(ShutdownSignals, PendingSignalsAreDiscardedOnDestruction) {
  {
    ShutdownSignals signals;
    kill(getpid(), SIGTERM);
  }  // had the pending SIGTERM been delivered on unblocking, the process would be dead
  sigset_t current;
  pthread_sigmask(SIG_BLOCK, nullptr, &current);
  EXPECT_EQ(sigismember(&current, SIGTERM), 0);  // the previous mask is back
}

}  // namespace
}  // namespace softgrasp::rt
