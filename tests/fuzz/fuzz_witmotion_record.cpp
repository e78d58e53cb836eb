// libFuzzer target: WitMotion combined-record decoder (see fuzz_stream.hpp for the property
// checked).
#include <memory>

#include "fuzz_stream.hpp"
#include "protocol/witmotion_record_decoder.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  imucal::protocol::WitmotionOptions o;
  o.time_source = imucal::protocol::WitmotionOptions::TimeSource::kDevice;
  imucal::fuzz::check_stream([&] { return std::make_unique<imucal::protocol::WitmotionRecordDecoder>(o); },
                             data, size);
  return 0;
}
