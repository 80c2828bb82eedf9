#include "sim/io/stop_signal.hpp"

#include <csignal>

namespace gd::sim {

namespace {

volatile std::sig_atomic_t& flag() {
  static volatile std::sig_atomic_t f = 0;
  return f;
}

extern "C" void on_stop_signal(int sig) {
  flag() = sig;
}

}  // namespace

void install_stop_handlers() {
  flag() = 0;
  std::signal(SIGINT, on_stop_signal);
  std::signal(SIGTERM, on_stop_signal);
  // Open MPI's mpirun forwards SIGUSR1 to every rank as it is; SIGINT and SIGTERM it follows
  // with SIGKILL after a few seconds, which a large checkpoint may not survive. Batch systems
  // send it ahead of a time limit (Slurm's --signal=B:USR1@300).
  std::signal(SIGUSR1, on_stop_signal);
}

int stop_requested() {
  return flag();
}

}  // namespace gd::sim
