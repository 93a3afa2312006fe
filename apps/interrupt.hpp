// SPDX-License-Identifier: MIT
#pragma once
/// @file interrupt.hpp
/// SIGINT and SIGTERM as a request to stop: the first one only sets a flag, which a run polls
/// between steps (a shell run then writes its checkpoint, a kinematic run stops between states),
/// so that the run unwinds normally, every temporary file is removed and every lock released. A
/// second signal of either kind ends the process at once (a stale `.partial-*` it may leave is
/// removed by the next run that claims the output).

namespace ctrfe::app {

/// Installs the handlers (once per process).
void install_interrupt_handlers();

/// The signal that asked the run to stop, or 0.
int interrupt_signal();

/// Throws Interrupted (exit 128 + signal) when a signal has asked to stop; `what` says where the
/// run stopped and what it left.
void throw_if_interrupted(const char* what);

}  // namespace ctrfe::app
