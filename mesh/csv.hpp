#pragma once
// The one CSV cell splitter of the project's strict readers (tweezers data, link tables).
#include <sstream>
#include <string>
#include <vector>

namespace erythro {

// The comma-separated cells of one line, each trimmed of spaces, tabs and '\r'.
inline std::vector<std::string> split_csv_line(const std::string& line) {
  std::vector<std::string> cells;
  std::stringstream ss(line);
  for (std::string c; std::getline(ss, c, ',');) {
    const auto b = c.find_first_not_of(" \t\r"), e = c.find_last_not_of(" \t\r");
    cells.push_back(b == std::string::npos ? "" : c.substr(b, e - b + 1));
  }
  return cells;
}

}  // namespace erythro
