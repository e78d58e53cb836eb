#include "transport/hidraw_device.hpp"

#include <linux/hidraw.h>
#include <sys/ioctl.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <fstream>

namespace imucal::transport {
namespace {

struct HidIdentity {
  std::string vid, pid, serial, name;
};

std::string lower(std::string text) {
  std::transform(text.begin(), text.end(), text.begin(),
                 [](char c) { return static_cast<char>(std::tolower(static_cast<unsigned char>(c))); });
  return text;
}

// HID_ID=0003:0000054C:00000CE6 → vid "054c", pid "0ce6"
std::optional<HidIdentity> read_uevent(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) return std::nullopt;
  HidIdentity id;
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("HID_ID=", 0) == 0) {
      const std::string value = line.substr(7);
      const std::size_t a = value.find(':'), b = value.rfind(':');
      if (a == std::string::npos || b == a) continue;
      const std::string v = value.substr(a + 1, b - a - 1), p = value.substr(b + 1);
      id.vid = lower(v.size() > 4 ? v.substr(v.size() - 4) : v);
      id.pid = lower(p.size() > 4 ? p.substr(p.size() - 4) : p);
    } else if (line.rfind("HID_UNIQ=", 0) == 0) {
      id.serial = line.substr(9);
    } else if (line.rfind("HID_NAME=", 0) == 0) {
      id.name = line.substr(9);
    }
  }
  return id;
}

bool matches(const HidIdentity& id, const transport::DeviceMatch& match) {
  if (!match.vid.empty() && match.vid != id.vid) return false;
  if (!match.pid.empty() && match.pid != id.pid) return false;
  if (!match.serial.empty() && lower(match.serial) != lower(id.serial)) return false;
  if (!match.description.empty() && id.name.find(match.description) == std::string::npos)
    return false;
  return true;
}

}  // namespace

std::optional<std::string> find_hidraw_device(const transport::DeviceMatch& match,
                                              const std::filesystem::path& sysfs_class_dir,
                                              const std::filesystem::path& dev_dir) {
  std::error_code ec;
  std::vector<std::string> names;
  for (const auto& entry : std::filesystem::directory_iterator(sysfs_class_dir, ec))
    names.push_back(entry.path().filename().string());
  // hidraw0 before hidraw1 before hidraw10: the order the kernel created them in
  std::sort(names.begin(), names.end(), [](const std::string& a, const std::string& b) {
    return a.size() != b.size() ? a.size() < b.size() : a < b;
  });
  for (const auto& name : names) {
    const auto id = read_uevent(sysfs_class_dir / name / "device" / "uevent");
    if (id && matches(*id, match)) return (dev_dir / name).string();
  }
  return std::nullopt;
}

std::error_code read_feature_report(int fd, std::uint8_t report_id, std::size_t length,
                                    std::vector<std::uint8_t>& report) {
  report.assign(std::max<std::size_t>(length, 1), 0);
  report[0] = report_id;
  const int n = ::ioctl(fd, HIDIOCGFEATURE(report.size()), report.data());
  if (n < 0) return {errno, std::generic_category()};
  report.resize(static_cast<std::size_t>(n));
  return {};
}

}  // namespace imucal::transport
