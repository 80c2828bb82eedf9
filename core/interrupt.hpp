#pragma once
// SIGINT and SIGTERM stop a tool cleanly: the handler only records the signal, and the work
// loops (every Progress::advance) turn it into an Interrupted exception, so unwinding removes the
// partial outputs and their locks and the tool exits with 128 + the signal's number. A handler
// may only set a volatile std::sig_atomic_t; that flag, a function-local static, is this
// module's one piece of process-wide mutable state (forced by the C signal API).
#include "core/error.hpp"

namespace gd {

class Interrupted : public Error {
 public:
  explicit Interrupted(int signal);
  int signal() const { return signal_; }

 private:
  int signal_;
};

// Installs the handlers for SIGINT and SIGTERM (idempotent) and clears the flag.
void install_interrupt_handlers();
// The signal received since, or 0.
int interrupt_signal();
// Throws Interrupted when a signal was received.
void throw_if_interrupted();

}  // namespace gd
