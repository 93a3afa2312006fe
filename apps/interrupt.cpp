// SPDX-License-Identifier: MIT
#include "apps/interrupt.hpp"

#include <unistd.h>

#include <csignal>
#include <string>

#include "apps/exit_status.hpp"

namespace ctrfe::app {

namespace {

volatile std::sig_atomic_t g_signal = 0;

extern "C" void on_stop_signal(int signal) {
  if (g_signal != 0) _exit(exit_interrupted + signal);  // the second one: now
  g_signal = signal;
}

}  // namespace

void install_interrupt_handlers() {
  struct sigaction action {};
  action.sa_handler = on_stop_signal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = 0;  // no SA_RESTART: a blocking wait returns EINTR and the run looks again
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
}

int interrupt_signal() { return static_cast<int>(g_signal); }

void throw_if_interrupted(const char* what) {
  const int s = interrupt_signal();
  if (s == 0) return;
  throw Interrupted(
      s, std::string("interrupted by ") + (s == SIGINT ? "SIGINT" : "SIGTERM") + ": " + what);
}

}  // namespace ctrfe::app
