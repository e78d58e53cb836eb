#include "transport/hidraw_reader.hpp"

#include <fcntl.h>

#include <cerrno>
#include <spdlog/spdlog.h>

#include "protocol/hid_decoder.hpp"
#include "protocol/protocol_descriptor.hpp"
#include "transport/hidraw_device.hpp"

namespace imucal::transport {

HidrawReader::HidrawReader(asio::io_context& io, const transport::DeviceConfig& device,
                           SampleRing& ring)
    : RecordReader(io, device, ring,
                   protocol::make_decoder(device.protocol, device.decoder_options())) {}

nlohmann::json HidrawReader::details() const {
  nlohmann::json out = {{"calibration_report", calibrated_}};
  if (!source().empty()) out["node"] = source();
  return out;
}

int HidrawReader::open_fd(std::string& what, std::error_code& ec) {
  std::string path = device().path;
  if (path.empty()) {
    const auto found = find_hidraw_device(device().match);
    if (!found) {
      what = "no hidraw device matches";
      ec = std::make_error_code(std::errc::no_such_device);
      return -1;
    }
    path = *found;
  }
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    ec = std::error_code(errno, std::generic_category());
    what = path + ": cannot open: " + ec.message();
    return -1;
  }
  set_source(path);
  return fd;
}

void HidrawReader::prepare(int fd) {
  auto* hid = dynamic_cast<protocol::HidDecoder*>(&decoder());
  if (hid == nullptr) return;
  const auto& calibration = hid->layout().calibration;
  if (calibration.format == protocol::HidLayout::Calibration::Format::kNone) return;
  std::vector<std::uint8_t> report;
  const std::error_code ec =
      read_feature_report(fd, calibration.feature_report_id, calibration.length, report);
  calibrated_ = !ec && hid->apply_feature_report(report);
  if (!calibrated_)
    spdlog::warn("device {}: no calibration feature report 0x{:02x} ({}); nominal scales apply",
                 device().name, calibration.feature_report_id,
                 ec ? ec.message() : "it does not match the layout");
}

}  // namespace imucal::transport
