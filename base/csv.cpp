#include "base/csv.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>

#include "base/error.hpp"

namespace erythro {

std::vector<std::string> split_csv_line(const std::string& line) {
  std::vector<std::string> cells;
  std::stringstream ss(line);
  for (std::string c; std::getline(ss, c, ',');) {
    const auto b = c.find_first_not_of(" \t\r"), e = c.find_last_not_of(" \t\r");
    cells.push_back(b == std::string::npos ? "" : c.substr(b, e - b + 1));
  }
  return cells;
}

namespace {

// Where each of `columns` stands in the header.
std::vector<size_t> column_positions(const std::string& path, const std::string& header_line,
                                     const std::vector<std::string>& columns) {
  const std::vector<std::string> header = split_csv_line(header_line);
  std::vector<size_t> col;
  for (const std::string& name : columns) {
    const auto n = std::count(header.begin(), header.end(), name);
    if (n == 0) throw Error(path + ":1: the header has no column '" + name + "'");
    if (n > 1) throw Error(path + ":1: the header names the column '" + name + "' twice");
    col.push_back(
        static_cast<size_t>(std::find(header.begin(), header.end(), name) - header.begin()));
  }
  return col;
}

// The whole cell as a finite number (std::stod alone accepts "1.5abc" and "nan").
double finite_cell(const std::string& cell, const std::string& where, const std::string& name) {
  size_t used = 0;
  double v = 0;
  try {
    v = std::stod(cell, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != cell.size() || !std::isfinite(v))
    throw Error(where + "'" + cell + "' is not a finite number (" + name + ")");
  return v;
}

}  // namespace

std::vector<CsvRow> read_numeric_csv(const std::string& path,
                                     const std::vector<std::string>& columns,
                                     const std::string& what,
                                     const std::vector<std::string>& may_be_empty) {
  std::ifstream in(path);
  if (!in) throw Error(path + ": cannot open " + what);
  std::string line;
  if (!std::getline(in, line)) {
    std::string names;
    for (const std::string& c : columns) names += (names.empty() ? "" : ", ") + c;
    throw Error(path + ": empty file, expected a CSV header with " + names);
  }
  const std::vector<size_t> col = column_positions(path, line, columns);
  std::vector<CsvRow> rows;
  for (int line_no = 2; std::getline(in, line); ++line_no) {
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    const std::vector<std::string> cells = split_csv_line(line);
    const std::string where = path + ":" + std::to_string(line_no) + ": ";
    CsvRow row{line_no, {}};
    for (size_t k = 0; k < columns.size(); ++k) {
      const bool optional =
          std::find(may_be_empty.begin(), may_be_empty.end(), columns[k]) != may_be_empty.end();
      if (col[k] >= cells.size() && !optional)
        throw Error(where + "the row has no value for '" + columns[k] + "'");
      row.values.push_back(optional && (col[k] >= cells.size() || cells[col[k]].empty())
                               ? std::numeric_limits<double>::quiet_NaN()
                               : finite_cell(cells[col[k]], where, columns[k]));
    }
    rows.push_back(std::move(row));
  }
  return rows;
}

}  // namespace erythro
