// Byte order of a multi-byte field in a layout file.
#pragma once

#include <cstdint>

namespace imucal::protocol {

enum class ByteOrder : std::uint8_t { kLittleEndian, kBigEndian };

}  // namespace imucal::protocol
