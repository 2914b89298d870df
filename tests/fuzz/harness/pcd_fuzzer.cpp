// The PCD reader (cloud::parse_point_cloud). Seeds: tests/fuzz/seeds/pcd/
// and the shipped target clouds.

#include "cloud_fuzzer.hpp"

extern "C" int LLVMFuzzerInitialize(int*, char***) { return 0; }

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  softgrasp::fuzz::fuzz_cloud(data, size, softgrasp::cloud::CloudFormat::kPcd, "fuzz.pcd");
  return 0;
}
