// libFuzzer target: MAVLink v1/v2 stream decoder (see fuzz_stream.hpp for the property checked).
#include <memory>

#include "fuzz_stream.hpp"
#include "protocol/mavlink_decoder.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  imucal::protocol::MavlinkOptions o;
  // A dialect message too, so that both verified and unverifiable frames are exercised.
  o.extra_messages.push_back({150, 134, 42, 42});
  imucal::fuzz::check_stream([&] { return std::make_unique<imucal::protocol::MavlinkDecoder>(o); }, data, size);
  return 0;
}
