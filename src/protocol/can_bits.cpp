#include "protocol/can_bits.hpp"

namespace imucal::protocol {

namespace {

// Position (byte * 8 + bit) of the field's i-th bit, most significant first for big endian,
// least significant first for little endian.
std::size_t bit_position(const BitField& f, std::size_t i) {
  if (f.byte_order == ByteOrder::kLittleEndian) return f.start_bit + i;
  std::size_t pos = f.start_bit;
  for (std::size_t k = 0; k < i; ++k) pos = pos % 8 == 0 ? pos + 15 : pos - 1;
  return pos;
}

}  // namespace

std::size_t bytes_needed(const BitField& f) {
  std::size_t max_byte = 0;
  for (std::size_t i = 0; i < f.length; ++i) {
    const std::size_t byte = bit_position(f, i) / 8;
    if (byte > max_byte) max_byte = byte;
  }
  return max_byte + 1;
}

std::uint64_t extract_bits(const std::uint8_t* data, const BitField& f) {
  std::uint64_t value = 0;
  if (f.byte_order == ByteOrder::kLittleEndian) {
    for (std::size_t i = 0; i < f.length; ++i) {
      const std::size_t pos = f.start_bit + i;
      value |= static_cast<std::uint64_t>((data[pos / 8] >> (pos % 8)) & 1u) << i;
    }
    return value;
  }
  std::size_t pos = f.start_bit;
  for (std::size_t i = 0; i < f.length; ++i) {
    value = (value << 1) | ((data[pos / 8] >> (pos % 8)) & 1u);
    pos = pos % 8 == 0 ? pos + 15 : pos - 1;
  }
  return value;
}

void insert_bits(std::uint8_t* data, const BitField& f, std::uint64_t value) {
  for (std::size_t i = 0; i < f.length; ++i) {
    // Bit i of the field counted from its LSB.
    const std::size_t from_msb = f.length - 1 - i;
    const std::size_t pos = f.byte_order == ByteOrder::kLittleEndian ? bit_position(f, i)
                                                                     : bit_position(f, from_msb);
    const auto mask = static_cast<std::uint8_t>(1u << (pos % 8));
    if ((value >> i) & 1u) {
      data[pos / 8] = static_cast<std::uint8_t>(data[pos / 8] | mask);
    } else {
      data[pos / 8] = static_cast<std::uint8_t>(data[pos / 8] & ~mask);
    }
  }
}

std::int64_t sign_extend(std::uint64_t raw, std::uint8_t length) {
  if (length == 0 || length >= 64) return static_cast<std::int64_t>(raw);
  const std::uint64_t sign = 1ull << (length - 1);
  return static_cast<std::int64_t>((raw ^ sign) - sign);
}

}  // namespace imucal::protocol
