// libFuzzer target: SocketCAN record decoder through the Bosch MM7.10 layout. The input is
// cut into 16-byte (can_frame) and 72-byte (canfd_frame) records, byte 0 choosing the mix;
// identifiers are steered towards the layout's so the counter logic is reached.
#include <cstring>

#include "protocol/can_decoder.hpp"
#include "protocol/function_sink.hpp"

using namespace imucal::protocol;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const CanLayout layout = CanLayout::load("bosch-mm7");
  if (size < 1) return 0;
  CanDecoder decoder(layout);
  std::size_t samples = 0;
  FunctionSink sink([&](const imucal::ImuSample&) { ++samples; });
  std::uint8_t mix = data[0];
  std::size_t pos = 1;
  std::int64_t t = 0;
  while (pos < size) {
    const std::size_t want = (mix & 1) ? kCanFdMtu : kCanMtu;
    mix = static_cast<std::uint8_t>((mix >> 1) | (mix << 7));
    std::uint8_t record[kCanFdMtu] = {};
    const std::size_t n = std::min(want, size - pos);
    std::memcpy(record, data + pos, n);
    pos += n;
    if (n >= 1 && (record[0] & 0x80)) {
      // Steer: one of the three layout ids, standard frame.
      const std::uint32_t ids[3] = {0x174, 0x178, 0x17C};
      const std::uint32_t id = ids[record[0] % 3];
      std::memcpy(record, &id, sizeof id);
    }
    decoder.feed({record, n == want ? want : n}, ++t, sink);
  }
  if (decoder.counters().samples != samples) __builtin_trap();
  return 0;
}
