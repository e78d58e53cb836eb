// hidraw devices: finding a node by USB identity from sysfs, and fetching a feature report
// (the DualSense/DS4 calibration) with HIDIOCGFEATURE.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <system_error>
#include <vector>

#include "transport/device_config.hpp"

namespace imucal::transport {

// The /dev node of the first hidraw device under `sysfs_class_dir` whose uevent
// (HID_ID=BUS:VID:PID, HID_UNIQ=serial, HID_NAME=name) matches. Tests pass a directory of
// their own that mimics /sys/class/hidraw.
std::optional<std::string> find_hidraw_device(
    const transport::DeviceMatch& match,
    const std::filesystem::path& sysfs_class_dir = "/sys/class/hidraw",
    const std::filesystem::path& dev_dir = "/dev");

// Feature report `report_id` of `length` bytes (report id included), or the error.
std::error_code read_feature_report(int fd, std::uint8_t report_id, std::size_t length,
                                    std::vector<std::uint8_t>& report);

}  // namespace imucal::transport
