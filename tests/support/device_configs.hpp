// Device configurations that many tests share.
#pragma once

#include <string>

#include "daemon/daemon_config.hpp"

namespace imucal::test_support {

// A WitMotion IMU named imu0 on the serial port at `path`.
inline transport::DeviceConfig serial_witmotion_device(const std::string& path = "/dev/ttyUSB0") {
  transport::DeviceConfig device;
  device.name = "imu0";
  device.transport = transport::Transport::serial;
  device.path = path;
  device.protocol = "witmotion";
  return device;
}

}  // namespace imucal::test_support
