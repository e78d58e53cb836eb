// libFuzzer target: PX4 ULog decoder (see fuzz_stream.hpp for the property checked).
#include <memory>

#include "fuzz_stream.hpp"
#include "protocol/ulog_decoder.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  imucal::fuzz::check_stream([] { return std::make_unique<imucal::protocol::UlogDecoder>(); }, data, size);
  return 0;
}
