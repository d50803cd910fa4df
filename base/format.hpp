#pragma once
// Numbers in messages, file names and docs: one formatter, so that a value reads the same
// wherever it is quoted.
#include <cstdio>
#include <string>

namespace erythro {

// `v` with `significant` significant digits, as printf's %g writes it: "200", "1e-07",
// "0.00409". 17 digits give back the same double when read.
inline std::string format_number(double v, int significant = 6) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.*g", significant, v);
  return buf;
}

}  // namespace erythro
