// libFuzzer target: ROS 1 bag decoder, with bz2 and lz4 chunks (see fuzz_stream.hpp for the
// property checked).
#include <memory>

#include "fuzz_stream.hpp"
#include "protocol/rosbag_decoder.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  imucal::fuzz::check_stream([] { return std::make_unique<imucal::protocol::RosbagDecoder>(); }, data, size);
  return 0;
}
