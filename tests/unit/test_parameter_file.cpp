// Parameter files as QGroundControl and Mission Planner save them (src/autopilot/parameter_file.hpp).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "autopilot/parameter_file.hpp"
#include "imucal/core/error.hpp"

namespace imucal::autopilot {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

TEST(parameter_file, reads_both_ground_stations_forms) {
  // GIVEN a QGroundControl file (header comments, tab-separated, CRLF)
  const Parameters qgc = parse_parameter_file(
      "# Onboard parameters for Vehicle 1\r\n#\r\n# Vehicle-Id Component-Id Name Value Type\r\n"
      "1\t1\tCAL_GYRO0_XOFF\t0.00123\t9\r\n1\t1\tSENS_BOARD_ROT\t0\t6\r\n",
      "a.params");
  EXPECT_EQ(qgc.size(), 2u);
  EXPECT_DOUBLE_EQ(qgc.at("CAL_GYRO0_XOFF"), 0.00123);
  // AND a Mission Planner file (commas, a space form, comments after values)
  const Parameters mp = parse_parameter_file("INS_GYROFFS_X,-0.002\nCOMPASS_OFS_X 12.5  # from the last calibration\n\n",
                                             "b.param");
  EXPECT_DOUBLE_EQ(mp.at("INS_GYROFFS_X"), -0.002);
  EXPECT_DOUBLE_EQ(mp.at("COMPASS_OFS_X"), 12.5);
}

TEST(parameter_file, bad_lines_are_named_with_their_line) {
  EXPECT_THAT([] { parse_parameter_file("A,1\nB,x\n", "f"); },
              ThrowsMessage<InputError>(HasSubstr("f:2: the value of B is not a finite number")));
  EXPECT_THAT([] { parse_parameter_file("A,1\nA,2\n", "f"); },
              ThrowsMessage<InputError>(HasSubstr("f:2: A is given twice")));
  EXPECT_THAT([] { parse_parameter_file("A,1,2\n", "f"); }, ThrowsMessage<InputError>(HasSubstr("f:1: expected")));
  EXPECT_THAT([] { parse_parameter_file("A_NAME_LONGER_THAN_16,1\n", "f"); },
              ThrowsMessage<InputError>(HasSubstr("not a parameter name")));
  EXPECT_THAT([] { parse_parameter_file("A,nan\n", "f"); }, ThrowsMessage<InputError>(HasSubstr("finite")));
}

TEST(parameter_file, written_files_read_back_as_the_same_floats) {
  const Parameters p = {{"CAL_GYRO0_XOFF", 0.0012345678}, {"CAL_ACC0_XSCALE", 1.0}, {"COMPASS_OFS_X", -123.456}};
  for (const std::string& text : {qgroundcontrol_parameter_file(p, 1, "imucal"),
                                  mission_planner_parameter_file(p, "imucal")}) {
    const Parameters back = parse_parameter_file(text, "written");
    ASSERT_EQ(back.size(), p.size()) << text;
    for (const auto& [name, value] : p) {
      EXPECT_EQ(static_cast<float>(back.at(name)), static_cast<float>(value)) << name << "\n" << text;
    }
  }
  EXPECT_EQ(parameter_value_text(1.0), "1");
  EXPECT_EQ(parameter_value_text(0.1), "0.1");
  EXPECT_EQ(qgroundcontrol_parameter_file({{"A", 2.5}}, 3, "x").find("3\t1\tA\t2.5\t9\n") != std::string::npos, true);
}

}  // namespace
}  // namespace imucal::autopilot
