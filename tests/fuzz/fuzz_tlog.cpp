// libFuzzer target: MAVLink .tlog decoder (see fuzz_stream.hpp for the property checked).
#include <memory>

#include "fuzz_stream.hpp"
#include "protocol/tlog_decoder.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  imucal::protocol::MavlinkOptions o;
  o.time_source = imucal::protocol::MavlinkOptions::TimeSource::kArrival;
  imucal::fuzz::check_stream([&] { return std::make_unique<imucal::protocol::TlogDecoder>(o); }, data, size);
  return 0;
}
