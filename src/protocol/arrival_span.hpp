// When the bytes of one transport read arrived. A read on the wake grid returns what the kernel
// gathered since the previous read; a steady device wrote those bytes evenly over that time, so
// a frame that ends k bytes into an n-byte read is taken to have arrived k/n of the way from
// the previous read to this one. Without that, every frame of one read would carry the read's
// time, and samples stamped by arrival would come in groups with equal times.
#pragma once

#include <cstddef>
#include <cstdint>

namespace imucal::protocol {

struct ArrivalSpan {
  // All bytes at one instant (one datagram, one record of a capture, a blocking read).
  constexpr ArrivalSpan(std::int64_t at_ns) noexcept  // NOLINT(google-explicit-constructor)
      : since_ns(at_ns), until_ns(at_ns) {}
  // Bytes gathered after since_ns, the last of them at until_ns.
  constexpr ArrivalSpan(std::int64_t since, std::int64_t until) noexcept
      : since_ns(since), until_ns(until < since ? since : until) {}

  // Arrival of the byte just before `end_offset` of a read of `read_size` bytes (ns).
  constexpr std::int64_t at(std::size_t end_offset, std::size_t read_size) const noexcept {
    if (end_offset >= read_size || read_size == 0) return until_ns;
    // (until - since) is at most a few grid periods, end_offset at most a read buffer: no
    // overflow in the product.
    return since_ns + (until_ns - since_ns) * static_cast<std::int64_t>(end_offset) /
                          static_cast<std::int64_t>(read_size);
  }

  std::int64_t since_ns;
  std::int64_t until_ns;
};

}  // namespace imucal::protocol
