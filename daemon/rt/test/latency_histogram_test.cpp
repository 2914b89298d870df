// LatencyHistogram: bucket layout, percentile accuracy against exact ranks,
// edge cases.

#include "softgrasp/rt/latency_histogram.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <random>
#include <vector>

namespace softgrasp::rt {
namespace {

using H = LatencyHistogram;

TEST(LatencyHistogram, BucketsTileTheRangeWithoutGaps) {
  // Every µs value falls in the bucket whose end is just above it, and the
  // buckets are contiguous: end(b) is the first value of b + 1.
  for (std::uint32_t b = 0; b + 1 < H::kBucketCount; ++b) {
    const std::uint64_t end = H::bucket_end_us(b);
    ASSERT_EQ(H::bucket_of(end - 1), b) << "bucket " << b;
    ASSERT_EQ(H::bucket_of(end), b + 1) << "bucket " << b;
  }
  EXPECT_EQ(H::bucket_end_us(H::kBucketCount - 1), std::uint64_t{1} << H::kMaxBits);
}

TEST(LatencyHistogram, ResolutionIsOneMicrosecondBelow512AndRelativeAbove) {
  for (std::uint64_t v = 0; v < 512; ++v) EXPECT_EQ(H::bucket_end_us(H::bucket_of(v)), v + 1);
  for (std::uint64_t v : {600ull, 1000ull, 5000ull, 10000ull, 1000000ull}) {
    const std::uint32_t b = H::bucket_of(v);
    const std::uint64_t width = H::bucket_end_us(b) - (b == 0 ? 0 : H::bucket_end_us(b - 1));
    EXPECT_LE(static_cast<double>(width), static_cast<double>(v) / 256.0 + 1e-9) << v;
  }
}

TEST(LatencyHistogram, EmptyReportsZero) {
  const auto h = std::make_unique<H>();
  EXPECT_EQ(h->count(), 0u);
  EXPECT_EQ(h->percentile_ns(0.99), 0);
  EXPECT_EQ(h->max_ns(), 0);
  EXPECT_EQ(h->mean_ns(), 0.0);
}

TEST(LatencyHistogram, PercentilesMatchExactRanksWithinOneBucket) {
  std::mt19937_64 rng(42);
  // Heavy-tailed, like lateness: mostly a few µs, some hundreds, rare ms.
  std::lognormal_distribution<double> dist(std::log(8000.0), 1.2);
  std::vector<std::int64_t> values(200000);
  for (auto& v : values) v = static_cast<std::int64_t>(dist(rng));
  auto h = std::make_unique<H>();
  for (const auto v : values) h->record(v);
  std::sort(values.begin(), values.end());
  for (const double q : {0.5, 0.9, 0.99, 0.999, 1.0}) {
    const auto rank = static_cast<std::size_t>(std::ceil(q * static_cast<double>(values.size())));
    const std::int64_t exact = values[rank - 1];
    const std::int64_t reported = h->percentile_ns(q);
    // Never below the exact value; above it by at most the bucket width
    // (1 µs below 512 µs, 1/256 of the value above).
    EXPECT_GE(reported, exact) << "q=" << q;
    const double tolerance = std::max(1000.0, static_cast<double>(exact) / 256.0) + 1000.0;
    EXPECT_LE(static_cast<double>(reported - exact), tolerance) << "q=" << q;
  }
  EXPECT_EQ(h->max_ns(), values.back());
  EXPECT_EQ(h->percentile_ns(1.0), values.back());
}

TEST(LatencyHistogram, MeanIsExact) {
  auto h = std::make_unique<H>();
  h->record(1000);
  h->record(3000);
  h->record(-50);  // clamped to 0
  EXPECT_DOUBLE_EQ(h->mean_ns(), 4000.0 / 3.0);
}

TEST(LatencyHistogram, OverflowCountsAndReportsTheMax) {
  auto h = std::make_unique<H>();
  h->record(10'000);
  h->record(60'000'000'000);  // 60 s
  EXPECT_EQ(h->overflow(), 1u);
  EXPECT_EQ(h->percentile_ns(1.0), 60'000'000'000);
  EXPECT_EQ(h->percentile_ns(0.5), 11'000);
  h->reset();
  EXPECT_EQ(h->count(), 0u);
  EXPECT_EQ(h->overflow(), 0u);
}

}  // namespace
}  // namespace softgrasp::rt
