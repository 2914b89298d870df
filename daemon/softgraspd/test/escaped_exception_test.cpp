// softgraspd's last handler: any exception, std or not, is a line on stderr
// and kExitRuntimeError.

#include "escaped_exception.hpp"

#include <gtest/gtest.h>

#include <new>
#include <stdexcept>
#include <string>

#include "exit_codes.hpp"

namespace {

using softgrasp::daemon::kExitRuntimeError;
using softgrasp::daemon::report_escaped_exception;

template <typename E>
std::pair<int, std::string> report(E exception) {
  ::testing::internal::CaptureStderr();
  int code = -1;
  try {
    throw exception;
  } catch (...) {
    code = report_escaped_exception();
  }
  return {code, ::testing::internal::GetCapturedStderr()};
}

TEST(EscapedException, OutOfMemoryIsAMessageAndTheRuntimeErrorCode) {
  const auto [code, err] = report(std::bad_alloc());
  EXPECT_EQ(code, kExitRuntimeError);
  EXPECT_EQ(err, "softgraspd: failed: std::bad_alloc\n");
}

TEST(EscapedException, AnyStdExceptionNamesItsMessage) {
  const auto [code, err] = report(std::runtime_error("logger 'softgraspd' exists"));
  EXPECT_EQ(code, kExitRuntimeError);
  EXPECT_EQ(err, "softgraspd: failed: logger 'softgraspd' exists\n");
}

TEST(EscapedException, ANonStdExceptionIsStillReported) {
  const auto [code, err] = report(42);
  EXPECT_EQ(code, kExitRuntimeError);
  EXPECT_EQ(err, "softgraspd: failed: unknown exception\n");
}

}  // namespace
