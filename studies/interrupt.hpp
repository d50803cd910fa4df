#pragma once
// SIGINT and SIGTERM during a long run: the first one sets a flag that the run polls between
// steps, so that it writes its outputs and a checkpoint and exits (code 130) instead of dying
// mid-write; a second one ends the process at once.
#include <exception>

namespace erythro::studies {

// Installs the handlers (idempotent).
void catch_interrupts();
// Whether SIGINT or SIGTERM has arrived since catch_interrupts().
bool interrupted();
// Forgets an interrupt that has arrived, for a process that goes on after it (the Python
// module: the next call must not stop at once).
void clear_interrupts();

// Thrown by a run that has nothing to keep when interrupted (the network generator between its
// stages): it stops where it is, its outputs unwritten.
struct Interrupted : std::exception {
  const char* what() const noexcept override { return "interrupted"; }
};

}  // namespace erythro::studies
