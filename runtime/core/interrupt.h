// SIGINT and SIGTERM during offline work (render, view, info): the handler
// only records the signal; the loops that read, render and write frames poll
// interrupted() once a frame and return an Interrupted error, so the writers'
// destructors remove every temporary output, as on any other failure. A
// second signal ends the process at once (the default action).
#pragma once

namespace stfx {

// Installs the handlers (idempotent). `stfx run` installs its own.
void install_interrupt_handlers();
// True once SIGINT or SIGTERM arrived after install_interrupt_handlers().
bool interrupted();
// The signal that arrived (SIGINT when none did).
int interrupt_signal();
// "interrupted by SIGTERM" for messages.
const char* interrupt_name();
// Tests: sets the flag as the handler would.
void simulate_interrupt(int signal);

}  // namespace stfx
