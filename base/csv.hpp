#pragma once
// The project's strict CSV readers (tweezers data, link force-extension tables, network
// statistics): one cell splitter, and one reader of tables of named numeric columns whose errors
// name the file, line and column.
#include <string>
#include <vector>

namespace erythro {

// The comma-separated cells of one line, each trimmed of spaces, tabs and '\r'.
std::vector<std::string> split_csv_line(const std::string& line);

// One data row of a numeric table: its 1-based line in the file and the values of the columns
// asked for, in the order asked.
struct CsvRow {
  int line = 0;
  std::vector<double> values;
};

// Reads `path`: a header line that names each of `columns` exactly once (in any order, among
// others), then rows with a finite number in each of those columns; blank lines are skipped.
// Throws erythro::Error naming the file (`what` says what it should be: "the experiment file")
// and the line and column at fault. Zero data rows are returned as such: the caller says how
// many it needs.
// Cells of the columns in `may_be_empty` may be empty: they read as NaN (e.g. an error bar a
// data set does not give).
std::vector<CsvRow> read_numeric_csv(const std::string& path,
                                     const std::vector<std::string>& columns,
                                     const std::string& what,
                                     const std::vector<std::string>& may_be_empty = {});

}  // namespace erythro
