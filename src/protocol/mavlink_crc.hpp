// CRC-16/MCRF4XX as MAVLink uses it: poly 0x1021 reflected (0x8408), init 0xFFFF, no final
// xor. The frame CRC covers the bytes after the start marker up to the payload's end, then
// the message's CRC_EXTRA byte.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

namespace imucal::protocol::mavlink {

inline constexpr std::uint16_t kCrcInit = 0xFFFF;

// The reference byte step (MAVLink's crc_accumulate), kept for the table and for tests.
constexpr std::uint16_t crc_accumulate(std::uint8_t byte, std::uint16_t crc) {
  std::uint8_t tmp = static_cast<std::uint8_t>(byte ^ static_cast<std::uint8_t>(crc & 0xFF));
  tmp = static_cast<std::uint8_t>(tmp ^ static_cast<std::uint8_t>(tmp << 4));
  return static_cast<std::uint16_t>((crc >> 8) ^ (tmp << 8) ^ (tmp << 3) ^ (tmp >> 4));
}

// Slicing-by-4 tables: kCrcTables[0] is the byte table, kCrcTables[k][i] the CRC of byte i
// followed by k zero bytes, so four bytes fold in with four independent lookups.
inline constexpr std::array<std::array<std::uint16_t, 256>, 4> kCrcTables = [] {
  std::array<std::array<std::uint16_t, 256>, 4> t{};
  for (unsigned i = 0; i < 256; ++i) t[0][i] = crc_accumulate(static_cast<std::uint8_t>(i), 0);
  for (std::size_t k = 1; k < 4; ++k) {
    for (unsigned i = 0; i < 256; ++i) {
      const std::uint16_t prev = t[k - 1][i];
      t[k][i] = static_cast<std::uint16_t>((prev >> 8) ^ t[0][prev & 0xFF]);
    }
  }
  return t;
}();

// Equivalent of folding crc_accumulate over the bytes (checked against it in the tests).
constexpr std::uint16_t crc16(const std::uint8_t* data, std::size_t size,
                              std::uint16_t crc = kCrcInit) {
  const auto& t = kCrcTables;
  std::size_t i = 0;
  for (; i + 4 <= size; i += 4) {
    const unsigned x = crc ^ (static_cast<unsigned>(data[i]) | static_cast<unsigned>(data[i + 1]) << 8);
    crc = static_cast<std::uint16_t>(t[3][x & 0xFF] ^ t[2][(x >> 8) & 0xFF] ^ t[1][data[i + 2]] ^
                                     t[0][data[i + 3]]);
  }
  for (; i < size; ++i) crc = static_cast<std::uint16_t>((crc >> 8) ^ t[0][(crc ^ data[i]) & 0xFF]);
  return crc;
}

}  // namespace imucal::protocol::mavlink
