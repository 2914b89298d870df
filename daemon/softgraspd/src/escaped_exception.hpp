#pragma once
// The last handler of softgraspd's main(): what escapes every branch that
// knows its exit code (setup, the run) still ends the process with a
// message and an exit code, never std::terminate's abort.

namespace softgrasp::daemon {

/// Call inside a `catch (...)`: prints "softgraspd: failed: <what>" on
/// stderr ("unknown exception" for a non-std one) and returns
/// kExitRuntimeError. Never throws; no formatting, so it works when memory
/// ran out.
int report_escaped_exception() noexcept;

}  // namespace softgrasp::daemon
