#pragma once
// Counts heap allocations made by the calling thread, so a test can assert
// that a real-time path allocates nothing after setup:
//
//   softgrasp::test_support::AllocationCounter counter;
//   step(model, workspace);           // the code under test
//   EXPECT_EQ(counter.allocations(), 0);
//
// Linking softgrasp_test_support replaces the global operator new/delete
// (and malloc-family calls made through them) with counting versions.
// C code that calls malloc directly (e.g. CHOLMOD) is counted by the
// malloc hooks in alloc_counter.cpp as well.

#include <cstddef>

namespace softgrasp::test_support {

class AllocationCounter {
 public:
  AllocationCounter();
  ~AllocationCounter();
  AllocationCounter(const AllocationCounter&) = delete;
  AllocationCounter& operator=(const AllocationCounter&) = delete;

  /// Number of allocations (new, new[], malloc, calloc, realloc) by this
  /// thread since construction.
  [[nodiscard]] std::size_t allocations() const;

 private:
  std::size_t start_;
};

}  // namespace softgrasp::test_support
