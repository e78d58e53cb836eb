// A ROS 2 bag named by its directory, as `ros2 bag record` writes one: metadata.yaml beside the
// storage files NAME_0.db3, NAME_1.db3, ... (sqlite3 storage, split by size or duration) or
// NAME_0.mcap.
#pragma once

#include <string>
#include <vector>

namespace imucal::capture {

// The files to read for `path`: {path} itself unless it is a directory; for a directory its
// `.db3` files, in the order of the number that ends their names (NAME_2 before NAME_10), or
// its one `.mcap` file. Throws InputError naming the directory when it holds neither, or several
// `.mcap` files (each of which is a bag of its own to rosbag2's MCAP storage).
std::vector<std::string> bag_storage_files(const std::string& path);

}  // namespace imucal::capture
