// Sample CSV (docs/contracts.md §2): header recognition, row parsing, the file reader and the writer.
// Suite names carry "csv" so that `ctest -R csv` selects them.
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "support/temp_dir.hpp"
#include "imucal/core/error.hpp"
#include "io/sample_csv.hpp"
#include "core/units.hpp"

namespace imucal::io {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

constexpr const char* kSpecHeader =
    "time_s,gyr_x_radps,gyr_y_radps,gyr_z_radps,acc_x_mps2,acc_y_mps2,acc_z_mps2,"
    "mag_x_uT,mag_y_uT,mag_z_uT";

using imucal::test_support::TempDir;

std::string read_all(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

ImuSample parse_ok(const CsvColumnMap& map, std::string_view row) {
  ImuSample s;
  std::string error;
  EXPECT_TRUE(map.parse_row(row, s, error)) << row << " -> " << error;
  return s;
}

std::string parse_error(const CsvColumnMap& map, std::string_view row) {
  ImuSample s;
  std::string error;
  EXPECT_FALSE(map.parse_row(row, s, error)) << row;
  return error;
}

std::string header_error(std::string_view header) {
  try {
    CsvColumnMap::from_header(header, "capture.csv");
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "header accepted: " << header;
  return {};
}

// ---------------------------------------------------------------------------------------------
// Header styles

TEST(sample_csv_header, spec_header_maps_every_sensor_in_si) {
  const auto map = CsvColumnMap::from_header(kSpecHeader, "t");
  EXPECT_EQ(map.sensors(), ImuSample::kGyro | ImuSample::kAccel | ImuSample::kMag);
  EXPECT_FALSE(map.time_is_ns());
  EXPECT_EQ(map.column_count(), 10u);
  EXPECT_TRUE(map.ignored_columns().empty());

  const ImuSample s = parse_ok(map, "1.5,0.1,-0.2,0.3,0.01,-9.81,1e-3,20,-5.5,40");
  EXPECT_EQ(s.time_ns, 1'500'000'000);
  EXPECT_EQ(s.present, ImuSample::kGyro | ImuSample::kAccel | ImuSample::kMag);
  // SI columns pass through unscaled, so the doubles are exactly the parsed ones.
  EXPECT_EQ(s.gyro_radps, (Vec3d{0.1, -0.2, 0.3}));
  EXPECT_EQ(s.accel_mps2, (Vec3d{0.01, -9.81, 1e-3}));
  EXPECT_EQ(s.mag_uT, (Vec3d{20.0, -5.5, 40.0}));
}

TEST(sample_csv_header, human_unit_suffixes_are_converted_to_si) {
  const auto map = CsvColumnMap::from_header(
      "time_s,gyr_x_dps,gyr_y_dps,gyr_z_dps,acc_x_g,acc_y_g,acc_z_g,mag_x_gauss,mag_y_gauss,"
      "mag_z_gauss",
      "t");
  const ImuSample s = parse_ok(map, "0,180,-90,1,1,-0.5,2,0.5,-0.25,1");
  EXPECT_DOUBLE_EQ(s.gyro_radps[0], units::kPi);
  EXPECT_DOUBLE_EQ(s.gyro_radps[1], -units::kPi / 2);
  EXPECT_DOUBLE_EQ(s.gyro_radps[2], units::kRadPerDeg);
  EXPECT_DOUBLE_EQ(s.accel_mps2[0], 9.80665);
  EXPECT_DOUBLE_EQ(s.accel_mps2[1], -0.5 * 9.80665);
  EXPECT_DOUBLE_EQ(s.accel_mps2[2], 2 * 9.80665);
  EXPECT_DOUBLE_EQ(s.mag_uT[0], 50.0);
  EXPECT_DOUBLE_EQ(s.mag_uT[1], -25.0);
  EXPECT_DOUBLE_EQ(s.mag_uT[2], 100.0);
}

TEST(sample_csv_header, tesla_and_mixed_units_per_axis) {
  const auto map =
      CsvColumnMap::from_header("time_s,mag_x_T,mag_y_uT,mag_z_gauss,gyr_x_radps,gyr_y_dps,"
                                "gyr_z_radps",
                                "t");
  EXPECT_EQ(map.sensors(), ImuSample::kMag | ImuSample::kGyro);
  const ImuSample s = parse_ok(map, "0,4.5e-5,45,0.45,1,90,1");
  EXPECT_DOUBLE_EQ(s.mag_uT[0], 45.0);
  EXPECT_DOUBLE_EQ(s.mag_uT[1], 45.0);
  EXPECT_DOUBLE_EQ(s.mag_uT[2], 45.0);
  EXPECT_DOUBLE_EQ(s.gyro_radps[1], units::kPi / 2);
  EXPECT_FALSE(s.has_accel());
}

TEST(sample_csv_header, time_ns_is_an_integer_column) {
  const auto map = CsvColumnMap::from_header("time_ns,acc_x_mps2,acc_y_mps2,acc_z_mps2", "t");
  EXPECT_TRUE(map.time_is_ns());
  EXPECT_EQ(map.sensors(), ImuSample::kAccel);
  EXPECT_EQ(parse_ok(map, "1700000000123456789,0,0,9.81").time_ns, 1700000000123456789);
  EXPECT_EQ(parse_ok(map, "-42,0,0,9.81").time_ns, -42);
  EXPECT_THAT(parse_error(map, "1.5,0,0,9.81"), HasSubstr("not an integer"));
}

TEST(sample_csv_header, xio_fusion_style) {
  const auto map = CsvColumnMap::from_header(
      "Time (s),Gyroscope X (deg/s),Gyroscope Y (deg/s),Gyroscope Z (deg/s),Accelerometer X (g),"
      "Accelerometer Y (g),Accelerometer Z (g),Magnetometer X (uT),Magnetometer Y (uT),"
      "Magnetometer Z (uT)\r\n",
      "sensor_data.csv");
  EXPECT_EQ(map.sensors(), ImuSample::kGyro | ImuSample::kAccel | ImuSample::kMag);
  // A row of the x-io example file, including its upper-case exponent.
  const ImuSample s = parse_ok(
      map, "135.3165627,0.01561945,-0.02935206,0.2400541,5.40E-05,-0.02336158,0.9956041,"
           "15.30037,1.174198,-40.62421\r");
  EXPECT_EQ(s.time_ns, 135'316'562'700);
  EXPECT_DOUBLE_EQ(s.gyro_radps[2], 0.2400541 * units::kRadPerDeg);
  EXPECT_DOUBLE_EQ(s.accel_mps2[0], 5.4e-5 * units::kStandardGravity_mps2);
  EXPECT_DOUBLE_EQ(s.accel_mps2[2], 0.9956041 * units::kStandardGravity_mps2);
  EXPECT_EQ(s.mag_uT[2], -40.62421);
}

TEST(sample_csv_header, fusion_style_other_units) {
  const auto map = CsvColumnMap::from_header(
      "Time (ns),Gyroscope X (rad/s),Gyroscope Y (rad/s),Gyroscope Z (rad/s),"
      "Accelerometer X (m/s^2),Accelerometer Y (m/s2),Accelerometer Z (m/s^2)",
      "t");
  EXPECT_TRUE(map.time_is_ns());
  EXPECT_EQ(map.sensors(), ImuSample::kGyro | ImuSample::kAccel);
}

TEST(sample_csv_header, broad_extra_columns_are_ignored) {
  const auto map = CsvColumnMap::from_header(
      std::string(kSpecHeader) + ",opt_qw,opt_qx,opt_qy,opt_qz,movement", "t");
  EXPECT_EQ(map.ignored_columns(),
            (std::vector<std::string>{"opt_qw", "opt_qx", "opt_qy", "opt_qz", "movement"}));
  // Occluded markers leave the optical cells empty; that is no concern of the IMU sample.
  const ImuSample s = parse_ok(map, "0.003500,3.9136012e-19,0.0031956979,-0.0085224427,"
                                    "0.048758288,0.011891212,9.7786481,-0.48408288,14.644446,"
                                    "-41.207035,,,,,0");
  EXPECT_EQ(s.time_ns, 3'500'000);
  EXPECT_EQ(s.gyro_radps[0], 3.9136012e-19);
  EXPECT_EQ(s.mag_uT[2], -41.207035);
  // Columns after the last mapped one are not even looked at.
  parse_ok(map, "0,1,2,3,4,5,6,7,8,9,not,a,number");
  parse_ok(map, "0,1,2,3,4,5,6,7,8,9");
}

TEST(sample_csv_header, unknown_columns_between_and_any_order) {
  const auto map = CsvColumnMap::from_header(
      "seq,mag_z_uT,mag_y_uT,mag_x_uT,temperature_C,time_s,gyr_x_raw", "t");
  EXPECT_EQ(map.sensors(), ImuSample::kMag);
  EXPECT_EQ(map.ignored_columns(),
            (std::vector<std::string>{"seq", "temperature_C", "gyr_x_raw"}));
  const ImuSample s = parse_ok(map, "17,3,2,1,25.5,2.25");
  EXPECT_EQ(s.time_ns, 2'250'000'000);
  EXPECT_EQ(s.mag_uT, (Vec3d{1.0, 2.0, 3.0}));
}

TEST(sample_csv_header, case_spaces_quotes_and_bom) {
  const auto map = CsvColumnMap::from_header(
      "\xEF\xBB\xBF\"Time_S\", GYR_X_RADPS , \"gyr_y_radps\",gyr_z_radps", "t");
  EXPECT_EQ(map.sensors(), ImuSample::kGyro);
  EXPECT_EQ(parse_ok(map, " 1 , 0.5 ,\t-0.5, +2").gyro_radps, (Vec3d{0.5, -0.5, 2.0}));
}

TEST(sample_csv_header, errors_name_the_source_and_column) {
  EXPECT_THAT(header_error("gyr_x_radps,gyr_y_radps,gyr_z_radps"),
              HasSubstr("capture.csv: header: no time column"));
  const std::string partial = header_error("time_s,acc_x_mps2,acc_y_mps2,gyr_x_radps,gyr_y_radps,"
                                           "gyr_z_radps");
  EXPECT_THAT(partial, HasSubstr("capture.csv: header: column 2 'acc_x_mps2'"));
  EXPECT_THAT(partial, HasSubstr("no accelerometer z column"));
  EXPECT_THAT(header_error("time_s,gyr_x_radps,gyr_y_radps,gyr_z_radps,gyr_x_dps"),
              HasSubstr("column 5 'gyr_x_dps' duplicates column 2 'gyr_x_radps'"));
  EXPECT_THAT(header_error("time_s,time_ns,gyr_x_radps,gyr_y_radps,gyr_z_radps"),
              HasSubstr("column 2 'time_ns' duplicates column 1 'time_s'"));
  EXPECT_THAT(header_error("time_s,temperature"), HasSubstr("no sensor columns"));
  EXPECT_THAT(header_error("\r\n"), HasSubstr("capture.csv: header: empty header line"));
}

TEST(sample_csv_header, default_map_parses_nothing) {
  const CsvColumnMap map;
  EXPECT_THAT(parse_error(map, "0,1,2,3"), HasSubstr("no header"));
}

TEST(sample_csv_header, try_from_header_does_not_throw) {
  CsvColumnMap map;
  std::string error;
  EXPECT_FALSE(CsvColumnMap::try_from_header("a,b,c", map, error));
  EXPECT_THAT(error, HasSubstr("no time column"));
  EXPECT_TRUE(CsvColumnMap::try_from_header(kSpecHeader, map, error));
  EXPECT_EQ(map.column_count(), 10u);
}

// ---------------------------------------------------------------------------------------------
// Rows

class sample_csv_row : public ::testing::Test {
 protected:
  CsvColumnMap map_ = CsvColumnMap::from_header(kSpecHeader, "t");
};

TEST_F(sample_csv_row, empty_triple_means_sensor_not_measured) {
  const ImuSample gyro_only = parse_ok(map_, "0.01,1,2,3,,,,,,");
  EXPECT_EQ(gyro_only.present, ImuSample::kGyro);
  EXPECT_EQ(gyro_only.accel_mps2, (Vec3d{0, 0, 0}));
  EXPECT_EQ(gyro_only.mag_uT, (Vec3d{0, 0, 0}));

  const ImuSample mag_only = parse_ok(map_, "0.02,,,,, , ,7,8,9");
  EXPECT_EQ(mag_only.present, ImuSample::kMag);
  EXPECT_EQ(mag_only.mag_uT, (Vec3d{7, 8, 9}));

  EXPECT_EQ(parse_ok(map_, "0.03,,,,,,,,,").present, 0);
}

TEST_F(sample_csv_row, absent_sensor_does_not_leak_previous_values) {
  ImuSample s;
  std::string error;
  ASSERT_TRUE(map_.parse_row("0,1,2,3,4,5,6,7,8,9", s, error));
  ASSERT_TRUE(map_.parse_row("1,,,,4,5,6,,,", s, error));
  EXPECT_EQ(s.present, ImuSample::kAccel);
  EXPECT_EQ(s.gyro_radps, (Vec3d{0, 0, 0}));
}

TEST_F(sample_csv_row, malformed_rows_are_reported_not_thrown) {
  EXPECT_THAT(parse_error(map_, "0,1,,3,4,5,6,7,8,9"),
              HasSubstr("column 3 (gyr_y_radps): empty, but other gyroscope axes"));
  EXPECT_THAT(parse_error(map_, "0,1,2,3,4,5,6,7,8,"),
              HasSubstr("column 10 (mag_z_uT): empty"));
  EXPECT_THAT(parse_error(map_, "0,1,2,abc,4,5,6,7,8,9"),
              HasSubstr("column 4 (gyr_z_radps): not a number: 'abc'"));
  EXPECT_THAT(parse_error(map_, "0,1,2,3.5x,4,5,6,7,8,9"), HasSubstr("not a number: '3.5x'"));
  EXPECT_THAT(parse_error(map_, "0,1,2,3 4,4,5,6,7,8,9"), HasSubstr("not a number"));
  EXPECT_THAT(parse_error(map_, "0,1,2,+-3,4,5,6,7,8,9"), HasSubstr("not a number"));
  EXPECT_THAT(parse_error(map_, "0,1,2,0x10,4,5,6,7,8,9"), HasSubstr("not a number"));
  EXPECT_THAT(parse_error(map_, "0,1,2,3,4,5,6"),
              HasSubstr("row has 7 columns, expected at least 10 (mag_z_uT)"));
  EXPECT_THAT(parse_error(map_, ",1,2,3,4,5,6,7,8,9"), HasSubstr("column 1 (time_s): empty time"));
  EXPECT_THAT(parse_error(map_, "abc,1,2,3,4,5,6,7,8,9"), HasSubstr("column 1 (time_s)"));
  EXPECT_THAT(parse_error(map_, "0,nan,2,3,4,5,6,7,8,9"), HasSubstr("not a finite number"));
  EXPECT_THAT(parse_error(map_, "0,1,inf,3,4,5,6,7,8,9"), HasSubstr("not a finite number"));
  EXPECT_THAT(parse_error(map_, "0,1,2,1e400,4,5,6,7,8,9"), HasSubstr("not a finite number"));
  EXPECT_THAT(parse_error(map_, "99999999999,1,2,3,4,5,6,7,8,9"), HasSubstr("time out of range"));
  EXPECT_THAT(parse_error(map_, ""), HasSubstr("row has 1 columns"));
}

TEST_F(sample_csv_row, long_garbage_cell_is_shortened_in_the_message) {
  const std::string error = parse_error(map_, "0," + std::string(500, 'q') + ",2,3,,,,,,");
  EXPECT_LT(error.size(), 120u);
  EXPECT_THAT(error, HasSubstr("...'"));
}

TEST_F(sample_csv_row, line_endings_and_signs) {
  const ImuSample s = parse_ok(map_, "+1.25,-0,+0.5,5e-1,,,,,,\r\n");
  EXPECT_EQ(s.time_ns, 1'250'000'000);
  EXPECT_TRUE(std::signbit(s.gyro_radps[0]));
  EXPECT_EQ(s.gyro_radps[1], 0.5);
  EXPECT_EQ(s.gyro_radps[2], 0.5);
}

TEST_F(sample_csv_row, a_value_below_the_smallest_double_reads_as_zero_of_its_sign) {
  const ImuSample s = parse_ok(map_, "0,1e-400,-1e-400,4.9e-324,,,,,,");
  EXPECT_EQ(s.gyro_radps[0], 0.0);
  EXPECT_TRUE(std::signbit(s.gyro_radps[1]));
  EXPECT_EQ(s.gyro_radps[2], std::numeric_limits<double>::denorm_min());
}

TEST_F(sample_csv_row, time_in_seconds_is_exact_to_the_nanosecond) {
  // A double holds only ~16 digits; these need 19.
  EXPECT_EQ(parse_ok(map_, "1700000000.123456789,,,,,,,,,").time_ns, 1700000000123456789);
  EXPECT_EQ(parse_ok(map_, "-1.000000001,,,,,,,,,").time_ns, -1000000001);
  // Beyond nanoseconds: round half away from zero.
  EXPECT_EQ(parse_ok(map_, "0.0000000015,,,,,,,,,").time_ns, 2);
  EXPECT_EQ(parse_ok(map_, "0.00000000149999,,,,,,,,,").time_ns, 1);
  EXPECT_EQ(parse_ok(map_, "-0.0000000015,,,,,,,,,").time_ns, -2);
  EXPECT_EQ(parse_ok(map_, ".5,,,,,,,,,").time_ns, 500'000'000);
  EXPECT_EQ(parse_ok(map_, "7.,,,,,,,,,").time_ns, 7'000'000'000);
  EXPECT_EQ(parse_ok(map_, "1.5e-3,,,,,,,,,").time_ns, 1'500'000);
  EXPECT_EQ(parse_ok(map_, "2E2,,,,,,,,,").time_ns, 200'000'000'000);
}

// ---------------------------------------------------------------------------------------------
// Decimal seconds

TEST(sample_csv_seconds, text_round_trip_over_the_whole_range) {
  const std::int64_t values[] = {0,
                                 1,
                                 -1,
                                 999'999'999,
                                 1'000'000'000,
                                 -1'000'000'000,
                                 135'326'642'000,
                                 std::numeric_limits<std::int64_t>::max(),
                                 std::numeric_limits<std::int64_t>::min() + 1};
  for (const std::int64_t ns : values) {
    char buf[kMaxSecondsChars];
    const auto w = seconds_to_chars(buf, buf + sizeof buf, ns);
    ASSERT_EQ(w.ec, std::errc{});
    std::int64_t back = 0;
    const auto r = seconds_from_chars(buf, w.ptr, back);
    ASSERT_EQ(r.ec, std::errc{}) << std::string(buf, w.ptr);
    EXPECT_EQ(r.ptr, w.ptr);
    EXPECT_EQ(back, ns) << std::string(buf, w.ptr);
  }
}

TEST(sample_csv_seconds, formatting) {
  const auto text = [](std::int64_t ns) {
    char buf[kMaxSecondsChars];
    return std::string(buf, seconds_to_chars(buf, buf + sizeof buf, ns).ptr);
  };
  EXPECT_EQ(text(0), "0.000000000");
  EXPECT_EQ(text(3'500'000), "0.003500000");
  EXPECT_EQ(text(-1), "-0.000000001");
  EXPECT_EQ(text(std::numeric_limits<std::int64_t>::min()), "-9223372036.854775808");
  char small[5];
  EXPECT_EQ(seconds_to_chars(small, small + sizeof small, 1).ec, std::errc::value_too_large);
}

TEST(sample_csv_seconds, parse_errors) {
  std::int64_t ns = 77;
  const auto parse = [&](std::string_view s) { return seconds_from_chars(s.data(), s.data() + s.size(), ns); };
  EXPECT_EQ(parse("").ec, std::errc::invalid_argument);
  EXPECT_EQ(parse("-").ec, std::errc::invalid_argument);
  EXPECT_EQ(parse(".").ec, std::errc::invalid_argument);
  EXPECT_EQ(parse("x1").ec, std::errc::invalid_argument);
  EXPECT_EQ(parse("9223372036.854775808").ec, std::errc::result_out_of_range);
  EXPECT_EQ(parse("92233720369").ec, std::errc::result_out_of_range);
  EXPECT_EQ(parse("1e300").ec, std::errc::result_out_of_range);
  EXPECT_EQ(ns, 77);  // untouched on error
  const std::string_view rest = "12.5,next";
  const auto r = parse(rest);
  EXPECT_EQ(r.ec, std::errc{});
  EXPECT_EQ(r.ptr, rest.data() + 4);
  EXPECT_EQ(ns, 12'500'000'000);
}

// ---------------------------------------------------------------------------------------------
// Reader

TEST(sample_csv_reader, reads_rows_with_crlf_bom_and_blank_lines) {
  const TempDir dir;
  const std::string path = dir.write(
      "a.csv", std::string("\xEF\xBB\xBF") + kSpecHeader + "\r\n" +
                   "0.0,1,2,3,4,5,6,7,8,9\r\n"
                   "\r\n"
                   "   \r\n"
                   "0.5,,,,4,5,6,,,\r\n"
                   "1.0,1,2,3,,,,,,");  // no newline at the end
  SampleCsvReader reader(path);
  EXPECT_EQ(reader.line_number(), 1u);
  EXPECT_EQ(reader.columns().sensors(), ImuSample::kGyro | ImuSample::kAccel | ImuSample::kMag);
  EXPECT_GT(reader.progress(), 0.0);

  ImuSample s;
  ASSERT_TRUE(reader.next(s));
  EXPECT_EQ(reader.line_number(), 2u);
  EXPECT_EQ(s.mag_uT[2], 9.0);
  ASSERT_TRUE(reader.next(s));
  EXPECT_EQ(reader.line_number(), 5u);
  EXPECT_EQ(s.present, ImuSample::kAccel);
  EXPECT_EQ(s.time_ns, 500'000'000);
  ASSERT_TRUE(reader.next(s));
  EXPECT_EQ(reader.line_number(), 6u);
  EXPECT_EQ(s.present, ImuSample::kGyro);
  EXPECT_EQ(reader.progress(), 1.0);
  EXPECT_FALSE(reader.next(s));
  EXPECT_FALSE(reader.next(s));
}

TEST(sample_csv_reader, bad_row_names_file_and_line_and_can_be_skipped) {
  const TempDir dir;
  const std::string path = dir.write("bad.csv", std::string(kSpecHeader) +
                                                    "\n0,1,2,3,,,,,,\n\n1,1,x,3,,,,,,\n2,4,5,6,,,,,,\n");
  SampleCsvReader reader(path);
  ImuSample s;
  ASSERT_TRUE(reader.next(s));
  try {
    reader.next(s);
    FAIL() << "no error for line 4";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr(path + ":4: column 3 (gyr_y_radps): not a number: 'x'"));
  }
  ASSERT_TRUE(reader.next(s));
  EXPECT_EQ(s.gyro_radps[0], 4.0);
  EXPECT_EQ(reader.line_number(), 5u);
}

TEST(sample_csv_reader, open_and_header_errors) {
  const TempDir dir;
  const auto message = [](const std::string& path) -> std::string {
    try {
      SampleCsvReader reader(path);
    } catch (const InputError& e) {
      return e.what();
    }
    return "no error";
  };
  const std::string missing = dir.file("missing.csv");
  EXPECT_THAT(message(missing), HasSubstr(missing + ": cannot open: No such file"));
  const std::string empty = dir.write("empty.csv", "");
  EXPECT_THAT(message(empty), HasSubstr(empty + ": empty file"));
  const std::string blank = dir.write("blank.csv", "\n\r\n  \n");
  EXPECT_THAT(message(blank), HasSubstr(blank + ": empty file"));
  const std::string bad = dir.write("bad.csv", "\ntime,gyr_x_radps\n");
  EXPECT_THAT(message(bad), HasSubstr(bad + ":2: header: no time column"));
  EXPECT_THAT(message(dir.file("")), HasSubstr("cannot open"));
}

TEST(sample_csv_reader, header_only_file_has_no_rows) {
  const TempDir dir;
  SampleCsvReader reader(dir.write("h.csv", std::string(kSpecHeader) + "\n"));
  ImuSample s;
  EXPECT_FALSE(reader.next(s));
  EXPECT_EQ(reader.progress(), 1.0);
}

TEST(sample_csv_reader, reads_from_a_pipe) {
  // A FIFO cannot be mapped, which exercises the read-everything path.
  const TempDir dir;
  const std::string fifo = dir.file("pipe.csv");
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  std::thread producer([&] {
    std::ofstream out(fifo, std::ios::binary);
    out << "time_ns,gyr_x_radps,gyr_y_radps,gyr_z_radps\n";
    for (int i = 0; i < 50'000; ++i) out << i << "," << i << ",0,0\n";
  });
  std::size_t rows = 0;
  {
    SampleCsvReader reader(fifo);
    ImuSample s;
    while (reader.next(s)) {
      EXPECT_EQ(s.time_ns, static_cast<std::int64_t>(rows));
      ++rows;
    }
  }
  producer.join();
  EXPECT_EQ(rows, 50'000u);
}

TEST(sample_csv_reader, protocol_probe) {
  EXPECT_TRUE(SampleCsvReader::looks_like_sample_csv(std::string(kSpecHeader) + "\n0,1,2"));
  EXPECT_TRUE(SampleCsvReader::looks_like_sample_csv("\xEF\xBB\xBF\r\nTime (s),Gyroscope X (deg/s),"
                                                     "Gyroscope Y (deg/s),Gyroscope Z (deg/s)\r\n"));
  // Only the first bytes of a long header: judged on its complete fields.
  EXPECT_TRUE(SampleCsvReader::looks_like_sample_csv("time_s,gyr_x_radps,gyr_y_rad"));
  EXPECT_FALSE(SampleCsvReader::looks_like_sample_csv("time_s,gyr_x_rad"));
  EXPECT_FALSE(SampleCsvReader::looks_like_sample_csv(""));
  EXPECT_FALSE(SampleCsvReader::looks_like_sample_csv("a,b,c\n1,2,3\n"));
  EXPECT_FALSE(SampleCsvReader::looks_like_sample_csv("(1700000000.000000) can0 123#DEADBEEF\n"));
  const char mavlink[] = "\xfd\x1c\x00\x00\x12\x01\x01\x1a\x00\x00,time_s,";
  EXPECT_FALSE(SampleCsvReader::looks_like_sample_csv(std::string_view(mavlink, sizeof mavlink - 1)));
  // A complete first line must be a complete header.
  EXPECT_FALSE(SampleCsvReader::looks_like_sample_csv("time_s,gyr_x_radps,gyr_y_radps\n0,1,2\n"));
}

// ---------------------------------------------------------------------------------------------
// Writer

ImuSample make_sample(std::int64_t t, std::uint8_t present, double base) {
  ImuSample s;
  s.time_ns = t;
  s.present = present;
  s.gyro_radps = {base, -base, 0.1};
  s.accel_mps2 = {base * 2, 9.80665, -0.0};
  s.mag_uT = {45.25, -1e-7, base * 3};
  return s;
}

TEST(sample_csv_writer, header_and_empty_cells_for_absent_sensors) {
  const TempDir dir;
  const std::string path = dir.file("out.csv");
  {
    SampleCsvWriter writer(path);
    writer.write(make_sample(3'500'000, ImuSample::kGyro | ImuSample::kMag, 0.5));
    writer.write(make_sample(-1, ImuSample::kAccel, 0.25));
    writer.write(make_sample(10'000'000'000, 0, 0));
    EXPECT_EQ(writer.rows_written(), 3u);
    writer.finish();
  }
  EXPECT_EQ(read_all(path), std::string(kSpecHeader) +
                                "\n0.003500000,0.5,-0.5,0.1,,,,45.25,-1e-07,1.5"
                                "\n-0.000000001,,,,0.5,9.80665,-0,,,"
                                "\n10.000000000,,,,,,,,,\n");
}

TEST(sample_csv_writer, a_temperature_column_round_trips_with_the_sensors_of_its_row) {
  // GIVEN a writer with the temperature column, and rows with and without a temperature
  const TempDir dir;
  const std::string path = dir.file("warm.csv");
  ImuSample warm = make_sample(1'000'000, ImuSample::kGyro | ImuSample::kTemperature, 0.5);
  warm.temperature_degC = 31.25;
  {
    SampleCsvWriter writer(path, true);
    writer.write(warm);
    writer.write(make_sample(2'000'000, ImuSample::kAccel, 0.25));
    writer.finish();
  }
  // THEN the header names it, and a row without one leaves its cell empty
  const std::string text = read_all(path);
  EXPECT_EQ(text.substr(0, text.find('\n')), std::string(kSpecHeader) + ",temperature_degC");
  EXPECT_NE(text.find(",31.25\n"), std::string::npos) << text;
  EXPECT_NE(text.find(",,,,\n"), std::string::npos) << text;  // no mag, no temperature
  // AND it reads back with the sample it came with
  SampleCsvReader reader(path);
  ImuSample back;
  ASSERT_TRUE(reader.next(back));
  EXPECT_EQ(back.present, ImuSample::kGyro | ImuSample::kTemperature);
  EXPECT_EQ(back.temperature_degC, 31.25);
  ASSERT_TRUE(reader.next(back));
  EXPECT_EQ(back.present, ImuSample::kAccel);
  EXPECT_FALSE(reader.next(back));
}

TEST(sample_csv_header, a_temperature_alone_is_no_sensor) {
  EXPECT_THAT(header_error("time_s,temperature_degC"), HasSubstr("no sensor columns"));
  const CsvColumnMap map = CsvColumnMap::from_header("time_s,temperature_degC,gyr_x_radps,gyr_y_radps,gyr_z_radps", "t");
  EXPECT_EQ(map.sensors(), ImuSample::kGyro);
  EXPECT_TRUE(map.ignored_columns().empty());
  ImuSample s;
  std::string error;
  // a row whose sensors are empty is no sample, whatever its temperature
  ASSERT_TRUE(map.parse_row("1.0,40.5,,,", s, error)) << error;
  EXPECT_EQ(s.present, 0);
  ASSERT_TRUE(map.parse_row("1.0,40.5,0.1,0.2,0.3", s, error)) << error;
  EXPECT_EQ(s.present, ImuSample::kGyro | ImuSample::kTemperature);
  EXPECT_EQ(s.temperature_degC, 40.5);
}

bool same_bits(const Vec3d& a, const Vec3d& b) {
  for (std::size_t i = 0; i < 3; ++i) {
    if (std::bit_cast<std::uint64_t>(a[i]) != std::bit_cast<std::uint64_t>(b[i])) return false;
  }
  return true;
}

TEST(sample_csv_writer, round_trip_is_bit_exact) {
  // Doubles from every binade (subnormals to 1e300, both signs) and arbitrary nanoseconds.
  std::mt19937_64 rng(20240601);
  const auto random_double = [&] {
    for (;;) {
      const double d = std::bit_cast<double>(rng());
      if (std::isfinite(d)) return d;
    }
  };
  std::uniform_int_distribution<std::int64_t> any_ns(std::numeric_limits<std::int64_t>::min() + 1,
                                                     std::numeric_limits<std::int64_t>::max());
  std::vector<ImuSample> written;
  for (int i = 0; i < 20'000; ++i) {
    ImuSample s;
    s.time_ns = i % 3 == 0 ? any_ns(rng) : i * 3'500'001LL;
    s.present = static_cast<std::uint8_t>(rng() % 8);
    const bool small = i % 2 == 0;  // typical sensor magnitudes as well as raw bit patterns
    for (Vec3d* v : {&s.gyro_radps, &s.accel_mps2, &s.mag_uT}) {
      for (double& x : *v) x = small ? std::ldexp(static_cast<double>(rng() % 100000) - 5e4, -14) : random_double();
    }
    written.push_back(s);
  }
  written.front().gyro_radps = {std::numeric_limits<double>::denorm_min(), -0.0,
                                std::numeric_limits<double>::max()};
  written.front().present = ImuSample::kGyro;

  const TempDir dir;
  const std::string path = dir.file("round.csv");
  SampleCsvWriter writer(path);
  for (const ImuSample& s : written) writer.write(s);
  writer.finish();

  SampleCsvReader reader(path);
  ImuSample back;
  for (const ImuSample& s : written) {
    ASSERT_TRUE(reader.next(back));
    ASSERT_EQ(back.time_ns, s.time_ns);
    ASSERT_EQ(back.present, s.present);
    const std::size_t line = reader.line_number();
    EXPECT_TRUE(!s.has_gyro() || same_bits(back.gyro_radps, s.gyro_radps)) << line;
    EXPECT_TRUE(!s.has_accel() || same_bits(back.accel_mps2, s.accel_mps2)) << line;
    EXPECT_TRUE(!s.has_mag() || same_bits(back.mag_uT, s.mag_uT)) << line;
  }
  EXPECT_FALSE(reader.next(back));
}

TEST(sample_csv_writer, path_output_appears_only_on_finish) {
  const TempDir dir;
  const std::string path = dir.write("out.csv", "old content\n");
  {
    SampleCsvWriter writer(path);
    for (int i = 0; i < 10'000; ++i) writer.write(make_sample(i, ImuSample::kGyro, i));
    EXPECT_EQ(read_all(path), "old content\n");
    writer.finish();
    EXPECT_THAT(read_all(path), HasSubstr("9999,-9999,0.1"));
  }
  EXPECT_EQ(dir.entry_count(), 1u);  // no temporary file left behind
}

TEST(sample_csv_writer, abandoned_writer_leaves_old_file_and_no_temporary) {
  const TempDir dir;
  const std::string path = dir.write("out.csv", "old content\n");
  {
    SampleCsvWriter writer(path);
    for (int i = 0; i < 10'000; ++i) writer.write(make_sample(i, ImuSample::kGyro, i));
    EXPECT_EQ(dir.entry_count(), 2u);
  }
  EXPECT_EQ(read_all(path), "old content\n");
  EXPECT_EQ(dir.entry_count(), 1u);
}

TEST(sample_csv_writer, stream_output) {
  std::FILE* f = std::tmpfile();
  ASSERT_NE(f, nullptr);
  {
    SampleCsvWriter writer(f, "stdout");
    writer.write(make_sample(1, ImuSample::kAccel, 1));
    writer.finish();
  }
  std::rewind(f);
  char buf[256] = {};
  const std::size_t n = std::fread(buf, 1, sizeof buf - 1, f);
  std::fclose(f);
  EXPECT_EQ(std::string(buf, n), std::string(kSpecHeader) + "\n0.000000001,,,,2,9.80665,-0,,,\n");
}

TEST(sample_csv_writer, cannot_create_names_the_path) {
  const TempDir dir;
  const std::string path = dir.file("no/such/dir/out.csv");
  try {
    SampleCsvWriter writer(path);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr(path + ": cannot create: No such file"));
  }
}

TEST(sample_csv_writer, write_error_is_reported_by_finish) {
  std::FILE* full = std::fopen("/dev/full", "w");
  if (full == nullptr) GTEST_SKIP() << "/dev/full not available";
  SampleCsvWriter writer(full, "/dev/full");
  writer.write(make_sample(1, ImuSample::kAccel, 1));
  EXPECT_THROW(writer.finish(), InputError);
  std::fclose(full);
}

// ---------------------------------------------------------------------------------------------
// The real recordings in the shared data folder, when present.

std::size_t count_rows(const std::string& path, std::uint8_t expect_present) {
  SampleCsvReader reader(path);
  ImuSample s;
  std::size_t rows = 0;
  std::int64_t last_ns = std::numeric_limits<std::int64_t>::min();
  while (reader.next(s)) {
    EXPECT_EQ(s.present, expect_present) << path << ":" << reader.line_number();
    EXPECT_GT(s.time_ns, last_ns) << path << ":" << reader.line_number();
    last_ns = s.time_ns;
    ++rows;
  }
  return rows;
}

TEST(sample_csv_real_data, xio_fusion_example) {
  const std::string path = IMUCAL_SOURCE_DIR "/../shared/data/fusion/sensor_data.csv";
  if (!fs::exists(path)) GTEST_SKIP() << path << " not present";
  EXPECT_EQ(count_rows(path, ImuSample::kGyro | ImuSample::kAccel | ImuSample::kMag), 13'514u);
}

TEST(sample_csv_real_data, broad_trial_09) {
  const std::string path =
      IMUCAL_SOURCE_DIR "/../shared/data/broad/09_undisturbed_fast_rotation_with_breaks_B.csv";
  if (!fs::exists(path)) GTEST_SKIP() << path << " not present";
  EXPECT_EQ(count_rows(path, ImuSample::kGyro | ImuSample::kAccel | ImuSample::kMag), 53'711u);
}

}  // namespace
}  // namespace imucal::io
