// Bit fields in a CAN payload with DBC conventions (Vector CANdb++):
//   little endian (Intel, "@1"): start_bit is the least significant bit, counted from bit 0
//     of byte 0 upwards;
//   big endian (Motorola, "@0"): start_bit is the most significant bit, numbered as
//     byte * 8 + bit (bit 7 = MSB of the byte); following bits run down a byte and continue at
//     bit 7 of the next byte.
#pragma once

#include <cstddef>
#include <cstdint>

#include "protocol/endianness.hpp"

namespace imucal::protocol {

struct BitField {
  std::uint16_t start_bit = 0;
  std::uint8_t length = 0;  // 1..64
  ByteOrder byte_order = ByteOrder::kLittleEndian;
};

// Highest payload byte index the field touches, plus one (the payload length it needs).
std::size_t bytes_needed(const BitField& field);
// Raw unsigned value; the caller has checked bytes_needed() against the payload length.
std::uint64_t extract_bits(const std::uint8_t* data, const BitField& field);
void insert_bits(std::uint8_t* data, const BitField& field, std::uint64_t value);
// Sign-extends a raw value of `length` bits.
std::int64_t sign_extend(std::uint64_t raw, std::uint8_t length);

}  // namespace imucal::protocol
