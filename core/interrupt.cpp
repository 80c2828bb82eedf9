#include "core/interrupt.hpp"

#include <csignal>
#include <string>

namespace gd {

namespace {

volatile std::sig_atomic_t& flag() {
  static volatile std::sig_atomic_t f = 0;
  return f;
}

extern "C" void on_signal(int sig) {
  flag() = sig;
}

}  // namespace

Interrupted::Interrupted(int signal)
    : Error(signal == SIGTERM   ? "SIGTERM"
            : signal == SIGUSR1 ? "SIGUSR1"
                                : "SIGINT",
            "interrupted; nothing was written under the output names"),
      signal_(signal) {}

void install_interrupt_handlers(InterruptSignals which) {
  flag() = 0;
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  const bool at_checkpoint = which == InterruptSignals::StopAtCheckpoint;
  if (at_checkpoint) sa.sa_flags = SA_RESTART;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  if (at_checkpoint) sigaction(SIGUSR1, &sa, nullptr);
}

int interrupt_signal() {
  return flag();
}

void throw_if_interrupted() {
  if (const int s = flag(); s != 0) throw Interrupted(s);
}

}  // namespace gd
