// CRC-32 (ISO-HDLC: polynomial 0x04C11DB7 reflected, init and final XOR 0xFFFFFFFF), as MCAP
// checks its chunks: zlib's crc32(), which computes this CRC several bytes at a time.
// Check value: "123456789" -> 0xCBF43926.
#pragma once

#include <cstdint>
#include <span>

namespace imucal::protocol {

std::uint32_t crc32(std::span<const std::uint8_t> bytes) noexcept;

}  // namespace imucal::protocol
