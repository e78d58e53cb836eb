// libFuzzer target: HID report decoder with the shipped DualSense and DualShock 4 layouts.
// Input: byte 0 picks the layout and report size; the rest is cut into reports (the first
// may be taken as the calibration feature report), each with an arrival time from the input.
#include <cstring>

#include "protocol/function_sink.hpp"
#include "protocol/hid_decoder.hpp"

using namespace imucal::protocol;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const HidLayout layouts[2] = {HidLayout::load("dualsense"), HidLayout::load("ds4")};
  if (size < 1) return 0;
  const std::uint8_t mode = data[0];
  HidDecoder decoder(layouts[mode & 1]);
  std::size_t pos = 1;
  if (mode & 2) {
    const std::size_t n = std::min<std::size_t>(size - pos, 48);
    (void)decoder.apply_feature_report({data + pos, n});
    pos += n;
  }
  const std::size_t report_size = (mode & 4) ? 64 : 1 + mode % 80;
  std::int64_t arrival = 0;
  std::size_t samples = 0;
  FunctionSink sink([&](const imucal::ImuSample& s) {
    ++samples;
    for (double x : s.gyro_radps) {
      if (!(x == x)) __builtin_trap();
    }
  });
  while (pos < size) {
    const std::size_t n = std::min(report_size, size - pos);
    arrival += static_cast<std::int64_t>(data[pos]) * 1'000'000;  // gaps up to 255 ms
    decoder.feed({data + pos, n}, arrival, sink);
    pos += n;
  }
  if (decoder.counters().samples != samples) __builtin_trap();
  return 0;
}
