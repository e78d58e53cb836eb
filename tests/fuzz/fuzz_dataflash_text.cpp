// libFuzzer target: ArduPilot DataFlash text-log decoder (see fuzz_stream.hpp for the property
// checked).
#include <memory>

#include "fuzz_stream.hpp"
#include "protocol/dataflash_text_decoder.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  imucal::fuzz::check_stream([] { return std::make_unique<imucal::protocol::DataflashTextDecoder>(); },
                             data, size);
  return 0;
}
