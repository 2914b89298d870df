// The cell config loader (config::parse_cell_config) on YAML text, as
// <tmp>/cells/cell.yaml beside the files the shipped cell names
// (../scenes/liver.yaml, ../dds/loopback.xml, which must exist). Seeds:
// config/cells/*.yaml and tests/fuzz/seeds/cell/.

#include "../fuzz_support.hpp"
#include "softgrasp/config/cell_config_loader.hpp"
#include "temp_tree.hpp"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  using namespace softgrasp;
  fuzz::link_shipped("scenes/liver.yaml", "config/scenes/liver.yaml");
  fuzz::link_shipped("dds/loopback.xml", "config/dds/loopback.xml");
  fuzz::write_temp("cells/placeholder", "");
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace softgrasp;
  const std::filesystem::path path = fuzz::temp_tree() / "cells" / "cell.yaml";
  fuzz::parses([&] { (void)config::parse_cell_config(fuzz::as_text(data, size), path); }, path.string());
  return 0;
}
