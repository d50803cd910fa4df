#pragma once
// SIGINT and SIGTERM during a long run: the first one sets a flag that the run polls between
// steps, so that it writes its outputs and a checkpoint and exits (code 130) instead of dying
// mid-write; a second one ends the process at once.
namespace erythro::studies {

// Installs the handlers (idempotent).
void catch_interrupts();
// Whether SIGINT or SIGTERM has arrived since catch_interrupts().
bool interrupted();
// Forgets an interrupt that has arrived, for a process that goes on after it (the Python
// module: the next call must not stop at once).
void clear_interrupts();

}  // namespace erythro::studies
