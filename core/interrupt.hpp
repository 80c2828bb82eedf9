#pragma once
// SIGINT and SIGTERM stop a tool cleanly: the handler only records the signal, and the work
// loops (every Progress::advance) turn it into an Interrupted exception, so unwinding removes the
// partial outputs and their locks and the tool exits with 128 + the signal's number. Work that
// stops at a point of its own choosing (sim run: at the end of a step, after a checkpoint) reads
// the same flag itself, with SIGUSR1 added, and tells its Progress not to throw. A handler may
// only set a volatile std::sig_atomic_t; that flag, a function-local static, is the project's
// one piece of process-wide mutable state (forced by the C signal API).
#include "core/error.hpp"

namespace gd {

class Interrupted : public Error {
 public:
  explicit Interrupted(int signal);
  int signal() const { return signal_; }

 private:
  int signal_;
};

enum class InterruptSignals {
  Stop,              // SIGINT and SIGTERM; interrupted system calls fail with EINTR
  StopAtCheckpoint,  // also SIGUSR1 (mpirun forwards it to every rank as it is, where SIGINT and
                     // SIGTERM are followed by SIGKILL; Slurm's --signal=B:USR1@300 sends it ahead
                     // of a time limit); system calls restart, so an HDF5 write or an MPI call in
                     // flight completes
};

// Installs the handlers (idempotent) and clears the flag.
void install_interrupt_handlers(InterruptSignals which = InterruptSignals::Stop);
// The signal received since, or 0.
int interrupt_signal();
// Throws Interrupted when a signal was received.
void throw_if_interrupted();

}  // namespace gd
