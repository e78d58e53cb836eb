// libFuzzer target: MCAP decoder (ROS 2 bags), with zstd and lz4 chunks (see fuzz_stream.hpp
// for the property checked).
#include <memory>

#include "fuzz_stream.hpp"
#include "protocol/mcap_decoder.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  imucal::fuzz::check_stream([] { return std::make_unique<imucal::protocol::McapDecoder>(); }, data, size);
  return 0;
}
