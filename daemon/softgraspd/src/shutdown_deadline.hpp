#pragma once
// The daemon always exits once asked to stop: a stop that takes longer
// than the deadline (a library call that never returns, e.g. dds_delete
// while Cyclone's timer thread spun on a ~0 deadline) ends the process
// with a line on stderr and the given exit code. Without it, SIGTERM
// would be ignored until systemd's SIGKILL (TimeoutStopSec), and outside
// systemd forever: the shutdown signals are blocked and read once.

#include <chrono>

namespace softgrasp::daemon {

/// Starts a detached thread that, `timeout` from now, writes "softgraspd:
/// shutdown did not finish within N s; exiting with code C" to stderr and
/// calls _exit(exit_code). It never returns control: a process that
/// finishes its shutdown in time simply exits first. Call once, when the
/// stop begins; the thread outlives every object (static destructors run
/// while it sleeps, and it touches nothing of them).
void arm_shutdown_deadline(std::chrono::milliseconds timeout, int exit_code);

}  // namespace softgrasp::daemon
