// ReadAheadFile: a file read by a background thread while its owner parses what is read, and
// SampleCsvReader on top of it, whose lines straddle the loader's chunks.
#include <unistd.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <string>
#include <string_view>

#include "support/temp_dir.hpp"
#include "imucal/core/error.hpp"
#include "io/read_ahead_file.hpp"
#include "io/sample_csv.hpp"

namespace imucal::io {
namespace {

using imucal::test_support::TempDir;
using ::testing::HasSubstr;

constexpr std::size_t kChunk = ReadAheadFile::kChunkBytes;

// Bytes that differ from one position to the next, so that a misplaced chunk shows.
std::string patterned_bytes(std::size_t size) {
  std::string s(size, '\0');
  for (std::size_t i = 0; i < size; ++i) s[i] = static_cast<char>((i * 131 + i / 977) & 0xFF);
  return s;
}

std::string_view read_everything(ReadAheadFile& file) {
  const std::size_t n = file.ready(file.expected_size());
  return {file.data(), n};
}

TEST(read_ahead_file, gives_the_file_in_both_access_modes) {
  const TempDir dir;
  const std::string content = patterned_bytes(3 * kChunk + 12345);
  const std::string path = dir.write("bytes.bin", content);
  for (const FileAccess access : {FileAccess::map, FileAccess::copy}) {
    ReadAheadFile file(path, access);
    EXPECT_EQ(file.expected_size(), content.size());
    // what ready() returns is never less than asked for, short of the end
    const std::size_t first = file.ready(10);
    EXPECT_GE(first, 10u);
    EXPECT_EQ(std::string_view(file.data(), first), std::string_view(content).substr(0, first));
    EXPECT_EQ(read_everything(file), content);
    EXPECT_TRUE(file.complete());
    EXPECT_EQ(file.ready(content.size() + 100), content.size());
  }
}

TEST(read_ahead_file, open_errors_name_the_path) {
  const TempDir dir;
  const std::string missing = dir.file("missing.bin");
  try {
    ReadAheadFile file(missing);
    FAIL() << "opened a missing file";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr(missing + ": cannot open: No such file"));
  }
  try {
    ReadAheadFile file(dir.file(""));
    FAIL() << "opened a directory";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("cannot open: Is a directory"));
  }
}

TEST(read_ahead_file, an_empty_file_is_complete_at_once) {
  const TempDir dir;
  ReadAheadFile file(dir.write("empty.bin", ""));
  EXPECT_EQ(file.ready(1), 0u);
  EXPECT_TRUE(file.complete());
}

TEST(read_ahead_file, a_file_removed_after_opening_is_still_read_whole) {
  const TempDir dir;
  const std::string content = patterned_bytes(5 * kChunk);
  const std::string path = dir.write("gone.bin", content);
  ReadAheadFile file(path, FileAccess::copy);
  ASSERT_EQ(::unlink(path.c_str()), 0);
  EXPECT_EQ(read_everything(file), content);
}

TEST(read_ahead_file, a_file_truncated_while_it_loads_gives_a_prefix_of_what_it_was) {
  // However far the loader got before the truncation, what it gives is the file's start as it
  // was, and no more than the file held.
  const TempDir dir;
  const std::string content = patterned_bytes(40 * kChunk);
  const std::string path = dir.write("shrinking.bin", content);
  ReadAheadFile file(path, FileAccess::copy);
  ASSERT_EQ(::truncate(path.c_str(), static_cast<off_t>(kChunk / 2)), 0);
  const std::string_view got = read_everything(file);
  EXPECT_LE(got.size(), content.size());
  EXPECT_EQ(got, std::string_view(content).substr(0, got.size()));
  EXPECT_EQ(file.expected_size(), got.size());
}

TEST(read_ahead_file, destroying_it_while_it_loads_stops_the_loader) {
  const TempDir dir;
  const std::string path = dir.write("big.bin", patterned_bytes(64 * kChunk));
  for (int i = 0; i < 5; ++i) {
    ReadAheadFile file(path, FileAccess::copy);
    EXPECT_GE(file.ready(1), 1u);
  }
}

// A sample CSV whose rows cross the loader's chunk boundaries at every kind of place: in a
// number, at a comma, and between the '\r' and '\n' of a line end.
std::string straddling_csv(std::size_t rows, std::size_t& crlf_split_row) {
  std::string text = "time_ns,gyr_x_radps,gyr_y_radps,gyr_z_radps\r\n";
  crlf_split_row = 0;
  for (std::size_t i = 0; i < rows; ++i) {
    std::string row = std::to_string(i) + "," + std::to_string(i % 1000) + ".25,-" +
                      std::to_string(i % 77) + ".5," + std::to_string(i * 3) + "\r\n";
    // Pad with blanks (allowed around a cell) so that this row's '\r' is the chunk's last byte.
    const std::size_t boundary = (text.size() / kChunk + 1) * kChunk;
    const std::size_t cr_at = text.size() + row.size() - 2;
    if (crlf_split_row == 0 && cr_at < boundary && boundary - cr_at <= 40 &&
        boundary - cr_at > 1) {
      row.insert(row.size() - 2, std::string(boundary - cr_at - 1, ' '));
      crlf_split_row = i;
    }
    text += row;
  }
  return text;
}

TEST(sample_csv_reader, rows_across_the_read_ahead_chunks_arrive_whole_and_in_order) {
  const TempDir dir;
  std::size_t crlf_split_row = 0;
  constexpr std::size_t kRows = 120'000;  // about 3.5 chunks
  const std::string text = straddling_csv(kRows, crlf_split_row);
  ASSERT_GT(text.size(), 3 * kChunk);
  ASSERT_GT(crlf_split_row, 0u);
  const std::string path = dir.write("straddling.csv", text);
  for (const FileAccess access : {FileAccess::map, FileAccess::copy}) {
    SampleCsvReader reader(path, access);
    ImuSample s;
    std::size_t row = 0;
    while (reader.next(s)) {
      ASSERT_LT(row, kRows);
      ASSERT_EQ(s.time_ns, static_cast<std::int64_t>(row));
      ASSERT_EQ(s.gyro_radps[0], static_cast<double>(row % 1000) + 0.25) << "row " << row;
      ASSERT_EQ(s.gyro_radps[1], -(static_cast<double>(row % 77) + 0.5)) << "row " << row;
      ASSERT_EQ(s.gyro_radps[2], static_cast<double>(row * 3)) << "row " << row;
      ASSERT_EQ(reader.line_number(), row + 2);
      ++row;
    }
    EXPECT_EQ(row, kRows);
    EXPECT_EQ(reader.progress(), 1.0);
  }
}

}  // namespace
}  // namespace imucal::io
