#pragma once
// The parts of the module, each registered by its own file.
#include <pybind11/pybind11.h>

namespace erythro::python {

void bind_energy(pybind11::module_& m);   // energy.cpp
void bind_studies(pybind11::module_& m);  // studies.cpp

// SIGINT and SIGTERM during a long call: studies::catch_interrupts()'s handlers replace
// Python's for the call's duration (Python's own cannot run while the GIL is released and C++
// holds the thread), so that the studies' polling of studies::interrupted() stops the run
// between Newton iterations; the destructor puts Python's handlers back and forgets the
// interrupt. stopped() says whether one arrived; the caller then raises KeyboardInterrupt.
// Scopes of calls in several threads nest (one interrupt stops them all).
class InterruptScope {
 public:
  InterruptScope();
  ~InterruptScope();
  InterruptScope(const InterruptScope&) = delete;
  InterruptScope& operator=(const InterruptScope&) = delete;
  bool stopped() const;
};

// Raises KeyboardInterrupt in Python (call with the GIL held).
[[noreturn]] void raise_keyboard_interrupt(const char* what);

}  // namespace erythro::python
