// The TetGen reader: one input holds both files, the .node text, a NUL
// byte, then the .ele text (no NUL: all of it is the .node, the .ele is
// empty). Seeds: tests/fuzz/seeds/tetgen/ (cubes written as TetGen does, with
// attributes, markers, comments, 0- and 1-based indices).

#include "mesh_checks.hpp"
#include "softgrasp/fem/mesh_io.hpp"

extern "C" int LLVMFuzzerInitialize(int*, char***) { return 0; }

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace softgrasp;
  const std::string_view input = fuzz::as_text(data, size);
  const std::size_t split = input.find('\0');
  const std::string_view node = input.substr(0, split);
  const std::string_view ele = split == std::string_view::npos ? std::string_view() : input.substr(split + 1);
  fem::TetMesh mesh;
  // A message may name either file.
  const auto parse = [&] { mesh = fem::parse_tetgen(node, "fuzz.node", ele, "fuzz.ele"); };
  try {
    parse();
    fuzz::check_mesh(mesh, "fuzz.ele");
  } catch (const core::InputError& e) {
    const std::string_view what = e.what();
    fuzz::check_message(what, what.find("fuzz.node") != std::string_view::npos ? "fuzz.node" : "fuzz.ele");
  }
  return 0;
}
