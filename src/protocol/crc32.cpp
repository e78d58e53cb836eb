#include "protocol/crc32.hpp"

#include <zlib.h>

#include <algorithm>
#include <limits>

namespace imucal::protocol {

std::uint32_t crc32(std::span<const std::uint8_t> bytes) noexcept {
  uLong crc = ::crc32(0L, Z_NULL, 0);
  const std::uint8_t* p = bytes.data();
  std::size_t left = bytes.size();
  while (left > 0) {  // zlib takes at most a uInt at a time
    const std::size_t n = std::min<std::size_t>(left, std::numeric_limits<uInt>::max());
    crc = ::crc32(crc, p, static_cast<uInt>(n));
    p += n;
    left -= n;
  }
  return static_cast<std::uint32_t>(crc);
}

}  // namespace imucal::protocol
