// Reading tweezers experiments and comparing a computed ramp with them.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "base/error.hpp"
#include "studies/experiment.hpp"
#include "tests/temp_path.hpp"

using namespace erythro;
using studies::TweezersPoint;

namespace {

std::string error_of(const std::string& path) {
  try {
    studies::read_tweezers_csv(path);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(Experiment, ReadsTheShippedMillsData) {
  const auto pts = studies::read_tweezers_csv(std::string(ERYTHRO_SOURCE_DIR) +
                                              "/studies/data/mills2004_tweezers.csv");
  ASSERT_EQ(pts.size(), 13u);
  EXPECT_DOUBLE_EQ(pts[0].force_pN, 0.0);
  EXPECT_DOUBLE_EQ(pts[0].axial_um, 7.77);
  EXPECT_DOUBLE_EQ(pts[2].transverse_um, 6.45);
  EXPECT_DOUBLE_EQ(pts[2].axial_err_um, 0.95);
}

TEST(Experiment, ColumnsInAnyOrderAndBadRowsNamed) {
  const auto ok = studies::read_tweezers_csv(test_support::write_temp(
      "order.csv",
      "transverse_err_um,force_pN,note,axial_um,transverse_um,axial_err_um\n"
      "0.1,50,x,12,5,0.2\n"));
  ASSERT_EQ(ok.size(), 1u);
  EXPECT_DOUBLE_EQ(ok[0].force_pN, 50);
  EXPECT_DOUBLE_EQ(ok[0].transverse_err_um, 0.1);
  const std::string h = "force_pN,axial_um,axial_err_um,transverse_um,transverse_err_um\n";
  EXPECT_NE(error_of(test_support::write_temp("nocol.csv", "force_pN,axial_um\n1,2\n"))
                .find(":1: the header has no column 'axial_err_um'"),
            std::string::npos);
  EXPECT_NE(error_of(test_support::write_temp("bad.csv", h + "1,2,3,4,5\n1,2x,3,4,5\n"))
                .find("bad.csv:3: '2x' is not a finite number (axial_um)"),
            std::string::npos);
  EXPECT_NE(error_of(test_support::write_temp("short.csv", h + "1,2,3\n"))
                .find(":2: the row has no value for 'transverse_um'"),
            std::string::npos);
  EXPECT_NE(error_of(test_support::write_temp("nan.csv", h + "1,nan,3,4,5\n"))
                .find("is not a finite number"),
            std::string::npos);
  EXPECT_NE(error_of(test_support::write_temp("empty.csv", h)).find("no data rows"),
            std::string::npos);
  EXPECT_NE(error_of("/nonexistent/x.csv").find("cannot open"), std::string::npos);
}

TEST(Experiment, ComparesByLinearInterpolationInsideTheRamp) {
  const std::vector<TweezersPoint> model = {
      {0, 7, 0, 7, 0}, {100, 12, 0, 5, 0}, {200, 14, 0, 4, 0}};
  const std::vector<TweezersPoint> exp = {
      {50, 10, 1, 6, 1}, {150, 13.5, 1, 4, 1}, {250, 15, 1, 4, 1}};
  const auto c = studies::compare(model, exp);
  ASSERT_EQ(c.size(), 2u);  // 250 pN is beyond the ramp
  EXPECT_DOUBLE_EQ(c[0].axial_model_um, 9.5);
  EXPECT_DOUBLE_EQ(c[0].transverse_model_um, 6.0);
  EXPECT_DOUBLE_EQ(c[1].axial_model_um, 13.0);
  EXPECT_DOUBLE_EQ(c[1].transverse_model_um, 4.5);
}
