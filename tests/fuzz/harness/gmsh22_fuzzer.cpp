// The Gmsh reader on MSH 2.2 (fuzz_gmsh: the harness supplies the
// $MeshFormat section). Seeds: the shipped 2.2 meshes without that section
// (run_fuzzer.cmake cuts it) and tests/fuzz/seeds/gmsh22/.

#include "mesh_checks.hpp"

extern "C" int LLVMFuzzerInitialize(int*, char***) { return 0; }

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  softgrasp::fuzz::fuzz_gmsh(data, size, "2.2", "fuzz22.msh");
  return 0;
}
