#include "transport/socketcan_reader.hpp"

#include <linux/can.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "protocol/can_layout.hpp"
#include "protocol/can_frame.hpp"
#include "protocol/protocol_descriptor.hpp"

namespace imucal::transport {
namespace {

std::vector<std::uint32_t> layout_ids(const transport::DeviceConfig& device) {
  protocol::CanLayout layout = protocol::CanLayout::load(device.layout);
  if (device.protocol_options.contains("ids"))
    layout.override_ids(device.protocol_options["ids"], device.name + ".options.ids");
  std::vector<std::uint32_t> ids;
  for (const auto& m : layout.messages)
    ids.push_back(m.extended ? (m.id | protocol::kCanEffFlag) : m.id);
  return ids;
}

std::error_code errno_code() { return {errno, std::generic_category()}; }

}  // namespace

SocketCanReader::SocketCanReader(asio::io_context& io, const transport::DeviceConfig& device,
                                 SampleRing& ring)
    : RecordReader(io, device, ring,
                   protocol::make_decoder(device.protocol, device.decoder_options())),
      filter_ids_(layout_ids(device)) {}

int SocketCanReader::open_fd(std::string& what, std::error_code& ec) {
  const int fd = ::socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (fd < 0) {
    ec = errno_code();
    what = "cannot create a CAN_RAW socket: " + ec.message();
    return -1;
  }
  const auto fail = [&](const std::string& step) {
    ec = errno_code();
    what = device().interface + ": " + step + ": " + ec.message();
    ::close(fd);
    return -1;
  };
  const unsigned index = ::if_nametoindex(device().interface.c_str());
  if (index == 0) return fail("no such interface");
  std::vector<can_filter> filters;
  for (std::uint32_t id : filter_ids_) {
    const bool extended = (id & protocol::kCanEffFlag) != 0;
    filters.push_back({id, (extended ? CAN_EFF_MASK : CAN_SFF_MASK) | CAN_EFF_FLAG | CAN_RTR_FLAG});
  }
  if (::setsockopt(fd, SOL_CAN_RAW, CAN_RAW_FILTER, filters.data(),
                   static_cast<socklen_t>(filters.size() * sizeof(can_filter))) != 0)
    return fail("cannot set the id filter");
  if (device().can_fd) {
    const int on = 1;
    if (::setsockopt(fd, SOL_CAN_RAW, CAN_RAW_FD_FRAMES, &on, sizeof on) != 0)
      return fail("cannot enable CAN FD frames");
  }
  sockaddr_can address{};
  address.can_family = AF_CAN;
  address.can_ifindex = static_cast<int>(index);
  if (::bind(fd, reinterpret_cast<sockaddr*>(&address), sizeof address) != 0)
    return fail("cannot bind");
  set_source(device().interface);
  return fd;
}

}  // namespace imucal::transport
