#pragma once
// SIGINT/SIGTERM/SIGUSR1 ask a run to stop at the end of the current step, write a checkpoint and
// exit (resumable with `sim run --resume`). A signal handler may only set a flag of type volatile
// std::sig_atomic_t; that flag is this module's one piece of process-wide mutable state (an
// exception to the no-globals rule the C++ signal API forces on us), kept as a function-local
// static behind these functions.
namespace gd::sim {

// Installs the handlers (idempotent) and clears the flag.
void install_stop_handlers();
// The signal number that asked to stop, or 0.
int stop_requested();

}  // namespace gd::sim
