// libFuzzer target: candump log decoder through the Bosch MM7.10 layout (see fuzz_stream.hpp).
#include <memory>

#include "fuzz_stream.hpp"
#include "protocol/candump_decoder.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const imucal::protocol::CanLayout layout = imucal::protocol::CanLayout::load("bosch-mm7");
  imucal::fuzz::check_stream([&] { return std::make_unique<imucal::protocol::CandumpDecoder>(layout); }, data, size);
  return 0;
}
