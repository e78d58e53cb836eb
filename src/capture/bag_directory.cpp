#include "capture/bag_directory.hpp"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <system_error>
#include <tuple>

#include "imucal/core/error.hpp"

namespace imucal::capture {
namespace {

// "bag_12.db3" -> ("bag_", 12): the split index rosbag2 appends, for ordering.
std::tuple<std::string, unsigned long long, std::string> split_order(const std::filesystem::path& file) {
  const std::string stem = file.stem().string();
  std::size_t digits = stem.size();
  while (digits > 0 && std::isdigit(static_cast<unsigned char>(stem[digits - 1])) != 0) --digits;
  const std::string number = stem.substr(digits);
  const unsigned long long index = number.empty() || number.size() > 18 ? 0 : std::stoull(number);
  return {stem.substr(0, digits), index, stem};
}

}  // namespace

std::vector<std::string> bag_storage_files(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_directory(path, ec)) return {path};
  std::vector<std::filesystem::path> db3, mcap;
  for (const auto& entry : std::filesystem::directory_iterator(path, ec)) {
    if (!entry.is_regular_file(ec)) continue;
    const std::string extension = entry.path().extension().string();
    if (extension == ".db3") db3.push_back(entry.path());
    if (extension == ".mcap") mcap.push_back(entry.path());
  }
  if (ec) throw InputError(path + ": cannot list the directory: " + ec.message());
  if (!db3.empty()) {
    std::sort(db3.begin(), db3.end(), [](const auto& a, const auto& b) { return split_order(a) < split_order(b); });
    std::vector<std::string> files;
    for (const auto& f : db3) files.push_back(f.string());
    return files;
  }
  if (mcap.size() == 1) return {mcap.front().string()};
  if (mcap.size() > 1) {
    throw InputError(path + ": a directory of " + std::to_string(mcap.size()) +
                     " MCAP files; give one of them (each MCAP file is a bag of its own)");
  }
  throw InputError(path + ": a directory without ROS 2 bag storage files (NAME_0.db3 or NAME_0.mcap)");
}

}  // namespace imucal::capture
