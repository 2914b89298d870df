#pragma once
// A fixed-size, allocation-free histogram of durations for the loop thread
// (wake-up lateness, execution time), in the HdrHistogram layout:
//  - values are counted in whole microseconds (the recorded value is
//    truncated: 0.0..0.999 µs counts as 0 µs);
//  - 0..511 µs: one bucket per microsecond (exact to 1 µs, which covers the
//    ≤ 100 µs lateness target);
//  - above, each doubling [2^k, 2^(k+1)) µs has 256 buckets, so a bucket is at
//    most 1/256 (0.4 %) of its value wide: 2 µs at 0.5-1 ms, 32 µs at 8-16 ms;
//  - up to 2^24 µs (16.8 s); longer values are counted in an overflow bucket;
//  - the exact maximum and the sum (for the mean) are kept beside.
// Percentiles are reported as the upper edge of the bucket holding the rank
// (never optimistic by more than nothing, pessimistic by at most one bucket),
// capped by the exact maximum.
// record() is O(1), branch-light and noexcept; the object is 35 KB, so keep
// it in a long-lived structure (not on a small stack).

#include <array>
#include <cstdint>

namespace softgrasp::rt {

class LatencyHistogram {
 public:
  static constexpr std::uint32_t kLinearBuckets = 512;  ///< 1 µs buckets below 512 µs
  static constexpr std::uint32_t kSubBuckets = 256;     ///< buckets per doubling above
  static constexpr std::uint32_t kLinearBits = 9;       ///< 2^9 = 512
  static constexpr std::uint32_t kMaxBits = 24;         ///< range: 2^24 µs
  static constexpr std::uint32_t kBucketCount = kLinearBuckets + (kMaxBits - kLinearBits) * kSubBuckets;

  /// Counts one value [ns]; negative values count as 0.
  void record(std::int64_t value_ns) noexcept;
  /// Forgets everything.
  void reset() noexcept;

  [[nodiscard]] std::uint64_t count() const noexcept { return count_; }
  [[nodiscard]] std::int64_t max_ns() const noexcept { return max_ns_; }
  /// Mean [ns]; 0 when empty.
  [[nodiscard]] double mean_ns() const noexcept;
  /// The q-quantile (q in [0, 1], e.g. 0.99) [ns]: the upper edge of the
  /// bucket holding the ceil(q·count)-th smallest value, capped by max_ns();
  /// 0 when empty.
  [[nodiscard]] std::int64_t percentile_ns(double q) const noexcept;
  /// Values beyond the histogram's range (still in max_ns and the percentiles as max).
  [[nodiscard]] std::uint64_t overflow() const noexcept { return overflow_; }

  /// Bucket index of a value in µs (public for the tests).
  [[nodiscard]] static std::uint32_t bucket_of(std::uint64_t value_us) noexcept;
  /// End of `bucket` [µs], exclusive: every value in it is below this.
  [[nodiscard]] static std::uint64_t bucket_end_us(std::uint32_t bucket) noexcept;

 private:
  std::array<std::uint64_t, kBucketCount> counts_{};
  std::uint64_t overflow_ = 0;
  std::uint64_t count_ = 0;
  std::int64_t max_ns_ = 0;
  long double sum_ns_ = 0;
};

}  // namespace softgrasp::rt
