// The Gmsh reader on MSH 4.1 (fuzz_gmsh: the harness supplies the
// $MeshFormat section). Seeds: the shipped 4.1 meshes without that section
// (run_fuzzer.cmake cuts it) and tests/fuzz/seeds/gmsh41/.

#include "mesh_checks.hpp"

extern "C" int LLVMFuzzerInitialize(int*, char***) { return 0; }

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  softgrasp::fuzz::fuzz_gmsh(data, size, "4.1", "fuzz41.msh");
  return 0;
}
