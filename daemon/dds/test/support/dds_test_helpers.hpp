#pragma once
// Helpers of the DDS tests: a topic prefix unique per test and process (so
// parallel ctest runs never cross-talk), the loopback config, bounded text.

#include <gtest/gtest.h>
#include <unistd.h>

#include <string>
#include <string_view>

#include "softgrasp/dds/sample_text.hpp"
#include "softgrasp/messages/samples.hpp"

namespace softgrasp::dds::test {

/// "t<pid>_<suite>_<test>": topic names differ between concurrent tests.
inline std::string unique_prefix() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string p = "t" + std::to_string(::getpid());
  if (info != nullptr) {
    p += '_';
    p += info->test_suite_name();
    p += '_';
    p += info->name();
  }
  for (char& c : p) {
    if (c == '/' || c == '.') c = '_';
  }
  return p;
}

inline std::string loopback_config() { return DDS_LOOPBACK_CONFIG; }

using dds::set_text;
inline std::string text(const messages::BoundedText& t) { return std::string(dds::text_of(t)); }

}  // namespace softgrasp::dds::test
