#include "protocol/witmotion_commands.hpp"

namespace imucal::protocol::witmotion {

Command write_register(std::uint8_t reg, std::uint16_t value) {
  return {kCommandHeader0, kCommandHeader1, reg, static_cast<std::uint8_t>(value & 0xFF),
          static_cast<std::uint8_t>(value >> 8)};
}

Command unlock() { return write_register(kRegKey, kUnlockKey); }  // FF AA 69 88 B5

Command save() { return write_register(kRegSave, 0x0000); }  // FF AA 00 00 00

Command read_registers(std::uint8_t first) { return write_register(kRegRead, first); }

std::optional<ReturnRate> return_rate_for(double hz) {
  // RRATE 0x01..0x09 and 0x0B (0x0A is 125 Hz on the WT931 only; 0x0C single, 0x0D none)
  static constexpr ReturnRate kRates[] = {{0x01, 0.2}, {0x02, 0.5}, {0x03, 1.0},  {0x04, 2.0},
                                          {0x05, 5.0}, {0x06, 10.0}, {0x07, 20.0}, {0x08, 50.0},
                                          {0x09, 100.0}, {0x0B, 200.0}};
  for (const ReturnRate& r : kRates)
    if (r.hz >= hz) return r;
  return std::nullopt;
}

std::optional<std::uint8_t> baud_code(unsigned baud) {
  static constexpr unsigned kBauds[] = {4800, 9600, 19200, 38400, 57600, 115200, 230400, 460800, 921600};
  for (std::uint8_t i = 0; i < sizeof kBauds / sizeof kBauds[0]; ++i)
    if (kBauds[i] == baud) return static_cast<std::uint8_t>(i + 1);  // 0x01 = 4800 ... 0x09 = 921600
  return std::nullopt;
}

}  // namespace imucal::protocol::witmotion
