#pragma once
// One exception type for every user-facing failure: the message names what is wrong and where
// (file, line, vertex, triangle or parameter). The command line prints it and exits non-zero.
#include <stdexcept>
#include <string>

namespace erythro {

class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace erythro
