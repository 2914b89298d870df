// The compliance hand-over: the triple buffer delivers the newest value
// and never the one being written; the updater thread computes snapshots
// for the configurations the loop publishes, and the cycle swaps them in
// and reports their age.

#include "softgrasp/loop/compliance_updater.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "loop_test_support.hpp"
#include "softgrasp/loop/triple_buffer.hpp"

namespace softgrasp::loop {
namespace {

using messages::Mode;
using test::FakeCell;

TEST(TripleBuffer, ReaderGetsTheNewestAndKeepsItsOwnUntilUpdate) {
  TripleBuffer<int> b([](int& v) { v = -1; });
  EXPECT_FALSE(b.update());
  b.back() = 1;
  b.publish();
  b.back() = 2;
  b.publish();  // 1 is overwritten before the reader looks: latest wins
  ASSERT_TRUE(b.update());
  EXPECT_EQ(b.front(), 2);
  b.back() = 3;  // writer fills the third buffer; the reader's value is untouched
  EXPECT_EQ(b.front(), 2);
  EXPECT_FALSE(b.update());
  b.publish();
  ASSERT_TRUE(b.update());
  EXPECT_EQ(b.front(), 3);
  EXPECT_EQ(b.published(), 3u);
}

TEST(TripleBuffer, ConcurrentWriterNeverTearsTheReadersValue) {
  struct Pair {
    std::uint64_t a = 0, b = 0;
  };
  TripleBuffer<Pair> buf([](Pair&) {});
  std::atomic<bool> done{false};
  std::thread writer([&] {
    for (std::uint64_t i = 1; i <= 200000; ++i) {
      buf.back().a = i;
      buf.back().b = ~i;
      buf.publish();
    }
    done = true;
  });
  std::uint64_t last = 0, seen = 0;
  while (true) {
    const bool finished = done.load();
    if (buf.update()) {
      const Pair p = buf.front();
      ASSERT_EQ(p.b, ~p.a);
      ASSERT_GE(p.a, last);
      last = p.a;
      ++seen;
    } else if (finished) {
      break;
    }
  }
  writer.join();
  EXPECT_GT(seen, 0u);
  EXPECT_EQ(last, 200000u);
}

TEST(ComplianceUpdater, ThreadPublishesSnapshotsTheCycleSwapsIn) {
  CycleConfig config = test::quick_config();
  config.compliance = ComplianceMode::kAsynchronous;
  config.max_compliance_age_s = 10.0;
  FakeCell cell(config);
  bool started = false;
  UpdaterOptions options;
  options.on_thread_start = [&started] { started = true; };
  ComplianceUpdater updater(cell.cycle.compliance_link(), options);
  updater.start();
  // Idle on the W computed at rest: no configuration time, age -1 (not the
  // time since the clock's epoch).
  cell.tick();
  EXPECT_EQ(cell.out->state.compliance_age_s, -1.0);
  cell.to_manipulating({0.0, 0.0, 0.01});
  // Tick (0.5 ms apart) until a snapshot was swapped in and 100 ticks ran;
  // a generous wall-clock cap for a loaded machine (no timing assert).
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  for (int k = 0;
       (k < 100 || cell.cycle.counters().compliance_swaps == 0) && std::chrono::steady_clock::now() < give_up;
       ++k) {
    cell.tick();
    std::this_thread::sleep_for(std::chrono::microseconds(500));
  }
  updater.stop();
  EXPECT_TRUE(started);
  EXPECT_GT(updater.published(), 0u);
  EXPECT_EQ(updater.failures(), 0u);
  // A thread snapshot is in use: it was swapped in, and it has a
  // configuration time (the one computed at rest has age -1, below). Its
  // serial says nothing here: serials count per engine (ComplianceSnapshot),
  // and the thread's first is 1 like the rest snapshot's, which failed this
  // test under TSan when only one snapshot was published in the window.
  EXPECT_GT(cell.cycle.counters().compliance_swaps, 0u);
  EXPECT_EQ(cell.cycle.mode(), Mode::kManipulating);
  // The age is "now − the tick time of the configuration it was computed at".
  EXPECT_GE(cell.out->state.compliance_age_s, 0.0);
  EXPECT_LT(cell.out->state.compliance_age_s, 10.0);
}

TEST(ComplianceUpdater, SnapshotMatchesASynchronousComputation) {
  // The snapshot computed off-thread for a configuration equals the one the
  // engine computes in place for the same configuration.
  CycleConfig config = test::quick_config();
  config.compliance = ComplianceMode::kAsynchronous;
  FakeCell cell(config);
  ComplianceLink link = cell.cycle.compliance_link();
  ComplianceUpdater updater(link);
  ModelConfiguration& c = link.configurations->back();
  c.positions = cell.scene.mesh.nodes;
  c.positions.col(cell.cycle.grasp_nodes()[0]).z() += 0.004;
  c.time_ns = 42;
  link.configurations->publish();
  ASSERT_TRUE(updater.run_once());
  ASSERT_TRUE(link.snapshots->update());
  const ComplianceSnapshot& s = link.snapshots->front();
  EXPECT_TRUE(s.valid);
  EXPECT_EQ(s.config_time_ns, 42);
  ComplianceEngine engine(*link.model, link.features, link.grasps);
  ComplianceSnapshot ref;
  engine.size(ref);
  ModelConfiguration rc;
  engine.size(rc);
  rc.positions = cell.scene.mesh.nodes;
  rc.positions.col(cell.cycle.grasp_nodes()[0]).z() += 0.004;
  ASSERT_EQ(engine.compute(rc, ref), fem::StepStatus::kOk);
  EXPECT_LT((s.jacobian - ref.jacobian).norm(), 1e-12 * (1.0 + ref.jacobian.norm()));
  EXPECT_LT((s.w_gg * s.w_gg_inverse - Eigen::MatrixXd::Identity(3, 3)).norm(), 1e-9);
  // And differs from the rest snapshot (the configuration mattered).
  ComplianceSnapshot rest;
  engine.size(rest);
  ModelConfiguration r0;
  engine.size(r0);
  ASSERT_EQ(engine.compute(r0, rest), fem::StepStatus::kOk);
  EXPECT_GT((rest.jacobian - ref.jacobian).norm(), 1e-6 * ref.jacobian.norm());
}

}  // namespace
}  // namespace softgrasp::loop
