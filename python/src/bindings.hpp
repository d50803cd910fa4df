#pragma once
// The parts of the module, each registered by its own file.
#include <pybind11/pybind11.h>

#include <optional>
#include <string>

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

// Runs a long study call as every binding does: without the GIL, with SIGINT (Ctrl-C) turned
// into the stop request the studies poll (studies::interrupted). An interrupted call raises
// KeyboardInterrupt("<what>: interrupted"), whatever the study did on the way out (returned
// early, threw RelaxStopped or Interrupted): what it keeps is in its outputs and checkpoint.
template <class Call>
auto run_study(const char* what, Call&& call) -> decltype(call()) {
  std::optional<decltype(call())> result;
  bool stopped = false;
  {
    pybind11::gil_scoped_release release;
    const InterruptScope interrupts;
    try {
      result.emplace(call());
    } catch (...) {
      if (!interrupts.stopped()) throw;  // an error of the study's own
    }
    stopped = interrupts.stopped();
  }
  if (stopped) raise_keyboard_interrupt((std::string(what) + ": interrupted").c_str());
  return std::move(*result);
}

}  // namespace erythro::python
