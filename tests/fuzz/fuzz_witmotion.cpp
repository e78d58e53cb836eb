// libFuzzer target: WitMotion stream decoder (see fuzz_stream.hpp for the property checked).
#include <memory>

#include "fuzz_stream.hpp"
#include "protocol/witmotion_decoder.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  imucal::protocol::WitmotionOptions o;
  o.time_source = size > 1 && (data[1] & 1) ? imucal::protocol::WitmotionOptions::TimeSource::kDevice
                                            : imucal::protocol::WitmotionOptions::TimeSource::kArrival;
  imucal::fuzz::check_stream([&] { return std::make_unique<imucal::protocol::WitmotionDecoder>(o); }, data, size);
  return 0;
}
