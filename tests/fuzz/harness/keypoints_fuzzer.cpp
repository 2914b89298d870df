// The key-point CSV reader. Seeds: the shipped key-point target and
// tests/fuzz/seeds/keypoints/.

#include "../fuzz_support.hpp"
#include "softgrasp/cloud/key_points.hpp"

extern "C" int LLVMFuzzerInitialize(int*, char***) { return 0; }

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace softgrasp;
  std::vector<cloud::KeyPoint> points;
  if (fuzz::parses([&] { points = cloud::parse_key_points(fuzz::as_text(data, size), "fuzz.csv"); },
                   "fuzz.csv")) {
    for (const cloud::KeyPoint& k : points) {
      if (!k.current.allFinite() || !k.target.allFinite())
        fuzz::finding("a non-finite key point passed", "fuzz.csv");
    }
  }
  return 0;
}
