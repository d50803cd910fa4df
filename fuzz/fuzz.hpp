#pragma once
// Shared by the libFuzzer targets: run a reader on the input; erythro::Error is the reader's
// correct answer to bad input, every other exception is a finding (abort, so libFuzzer saves
// the input as a crash).
#include <cstdio>
#include <cstdlib>
#include <exception>

#include "base/error.hpp"

namespace erythro::fuzz {

template <class F>
void expect_clean(F&& read) {
  try {
    read();
  } catch (const erythro::Error& e) {
    // The message must name the input and say what is wrong.
    if (e.what()[0] == '\0') {
      std::fprintf(stderr, "finding: erythro::Error with an empty message\n");
      std::abort();
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "finding: exception other than erythro::Error: %s\n", e.what());
    std::abort();
  } catch (...) {
    std::fprintf(stderr, "finding: non-standard exception\n");
    std::abort();
  }
}

}  // namespace erythro::fuzz
