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
}

int stop_requested() {
  return flag();
}

}  // namespace gd::sim
