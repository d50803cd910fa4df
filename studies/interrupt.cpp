#include "studies/interrupt.hpp"

#include <unistd.h>

#include <csignal>
#include <cstdlib>

namespace erythro::studies {

namespace {

volatile std::sig_atomic_t g_signal = 0;

extern "C" void on_signal(int sig) {
  if (g_signal != 0) std::_Exit(128 + sig);  // the second one: no more waiting
  g_signal = sig;
  const char msg[] =
      "\nerythro: interrupted; writing the outputs of the steps done and a checkpoint "
      "(again to quit at once)\n";
  [[maybe_unused]] const auto n = write(2, msg, sizeof msg - 1);
}

}  // namespace

void catch_interrupts() {
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

bool interrupted() {
  return g_signal != 0;
}

void clear_interrupts() {
  g_signal = 0;
}

}  // namespace erythro::studies
