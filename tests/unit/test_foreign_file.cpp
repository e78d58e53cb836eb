// Files of kinds imucal does not read are named in the error, with what imucal does read.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "io/foreign_file.hpp"

namespace {

using imucal::io::name_foreign_file;
using imucal::io::unrecognised_capture_message;

std::vector<std::uint8_t> bytes(const std::string& s) { return {s.begin(), s.end()}; }

TEST(foreign_file, known_kinds_are_named_by_their_magic) {
  // ROS 1 bags of format 2.0 are read (protocol "rosbag"); older ones are named
  EXPECT_TRUE(name_foreign_file(bytes("#ROSBAG V2.0\nE\0\0\0")).empty());
  EXPECT_EQ(name_foreign_file(bytes("#ROSBAG V1.2\n")), "a ROS 1 bag of an old version (1.x; imucal reads 2.0)");
  // MCAP is read (protocol "mcap"), so it is no foreign file
  EXPECT_TRUE(name_foreign_file(bytes(std::string("\x89MCAP0\r\n\x01", 9))).empty());
  EXPECT_EQ(name_foreign_file(bytes(std::string("SQLite format 3\0\x10\0", 18))),
            "an SQLite database (a ROS 2 .db3 bag?)");
  EXPECT_EQ(name_foreign_file(bytes(std::string("\x89HDF\r\n\x1a\n\0", 9))), "an HDF5 file");
  EXPECT_EQ(name_foreign_file(bytes(std::string("\xd4\xc3\xb2\xa1\x02\0", 6))),
            "a pcap packet capture");
  EXPECT_EQ(name_foreign_file(bytes(std::string("\x0a\x0d\x0d\x0a\x1c\0", 6))),
            "a pcapng packet capture");
  EXPECT_TRUE(name_foreign_file(bytes("time,gx,gy\n1,2,3\n")).empty());
  EXPECT_TRUE(name_foreign_file({}).empty());
}

TEST(foreign_file, the_message_says_what_the_file_is_and_what_is_read) {
  const std::string m = unrecognised_capture_message("x.h5", bytes(std::string("\x89HDF\r\n\x1a\n", 8)));
  EXPECT_EQ(m.find("x.h5: this is an HDF5 file; imucal reads"), 0u) << m;
  EXPECT_NE(m.find("PX4 ULog"), std::string::npos);
  const std::string u = unrecognised_capture_message("y.dat", bytes("hello\n"));
  EXPECT_NE(u.find("capture format not recognised"), std::string::npos) << u;
  EXPECT_NE(u.find("give the protocol"), std::string::npos) << u;
}

}  // namespace
