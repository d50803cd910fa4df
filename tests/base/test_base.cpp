// erythro::base: the number formatter and the strict numeric CSV reader that the link tables,
// the experiment files and the network statistics share.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>

#include "base/csv.hpp"
#include "base/error.hpp"
#include "base/format.hpp"
#include "tests/temp_path.hpp"

namespace erythro {
namespace {

using ::testing::HasSubstr;

std::string error_of(const std::string& path) {
  try {
    read_numeric_csv(path, {"a", "b"}, "the table");
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(Format, SignificantDigitsAsPrintfG) {
  EXPECT_EQ(format_number(200), "200");
  EXPECT_EQ(format_number(1e-7), "1e-07");
  EXPECT_EQ(format_number(0.0040912345, 4), "0.004091");
  EXPECT_EQ(format_number(1.0 / 3.0, 3), "0.333");
  // 17 digits read back as the same double.
  const double third = 1.0 / 3.0;
  EXPECT_EQ(std::stod(format_number(third, 17)), third);
}

TEST(Csv, SplitsAndTrimsCells) {
  EXPECT_EQ(split_csv_line(" a ,\tb\r"), (std::vector<std::string>{"a", "b"}));
  EXPECT_EQ(split_csv_line("1,,3"), (std::vector<std::string>{"1", "", "3"}));
}

TEST(Csv, ReadsNamedColumnsInAnyOrderWithTheirLines) {
  const auto rows =
      read_numeric_csv(test_support::write_temp("ok.csv", "note,b,a\nx,2,1\n\n y ,4.5,-3e2\n"),
                       {"a", "b"}, "the table");
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].line, 2);
  EXPECT_EQ(rows[0].values, (std::vector<double>{1, 2}));
  EXPECT_EQ(rows[1].line, 4);  // the blank line 3 is skipped, not renumbered
  EXPECT_EQ(rows[1].values, (std::vector<double>{-300, 4.5}));
  EXPECT_TRUE(
      read_numeric_csv(test_support::write_temp("header.csv", "a,b\n"), {"a", "b"}, "t").empty());
}

TEST(Csv, EveryErrorNamesFileLineAndColumn) {
  struct Bad {
    const char *name, *text, *what;
  };
  const Bad cases[] = {
      {"empty.csv", "", "empty.csv: empty file, expected a CSV header with a, b"},
      {"nocol.csv", "a,c\n1,2\n", "nocol.csv:1: the header has no column 'b'"},
      {"twice.csv", "a,b,a\n1,2,3\n", "twice.csv:1: the header names the column 'a' twice"},
      {"short.csv", "a,b\n1,2\n3\n", "short.csv:3: the row has no value for 'b'"},
      {"word.csv", "a,b\n1,2x\n", "word.csv:2: '2x' is not a finite number (b)"},
      {"nan.csv", "a,b\nnan,1\n", "nan.csv:2: 'nan' is not a finite number (a)"},
      {"blank.csv", "a,b\n,1\n", "blank.csv:2: '' is not a finite number (a)"},
  };
  for (const Bad& b : cases)
    EXPECT_THAT(error_of(test_support::write_temp(b.name, b.text)), HasSubstr(b.what)) << b.name;
  EXPECT_THAT(error_of(test_support::temp_path("missing.csv")),
              HasSubstr("missing.csv: cannot open the table"));
}

}  // namespace
}  // namespace erythro
