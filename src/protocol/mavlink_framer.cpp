#include "protocol/mavlink_framer.hpp"

#include <algorithm>

#include "protocol/byte_order.hpp"
#include "protocol/mavlink_crc.hpp"

namespace imucal::protocol {

using namespace mavlink;

MavlinkFramer::MavlinkFramer(std::span<const MessageInfo> extra) {
  auto add = [this](const MessageInfo& m) {
    if (m.id < by_small_id_.size()) {
      by_small_id_[m.id] = m;
      return;
    }
    const auto it = std::lower_bound(by_large_id_.begin(), by_large_id_.end(), m.id,
                                     [](const MessageInfo& a, std::uint32_t id) { return a.id < id; });
    if (it != by_large_id_.end() && it->id == m.id) {
      *it = m;
    } else {
      by_large_id_.insert(it, m);
    }
  };
  for (std::size_t i = 0; i < common_message_count(); ++i) add(common_messages()[i]);
  for (const auto& m : extra) add(m);
}

const MessageInfo* MavlinkFramer::find(std::uint32_t msgid) const noexcept {
  if (msgid < by_small_id_.size()) {
    const MessageInfo& m = by_small_id_[msgid];
    return m.max_length != 0 ? &m : nullptr;
  }
  const auto it = std::lower_bound(by_large_id_.begin(), by_large_id_.end(), msgid,
                                   [](const MessageInfo& a, std::uint32_t id) { return a.id < id; });
  return it != by_large_id_.end() && it->id == msgid ? &*it : nullptr;
}

MavlinkFramer::Check MavlinkFramer::check(const std::uint8_t* p, std::size_t n,
                                          MavlinkFrame& out) const noexcept {
  const bool v2 = p[0] == kStxV2;
  const std::size_t header = v2 ? kHeaderBytesV2 : kHeaderBytesV1;
  if (n < header) return Check::kNeedMore;
  out.version = v2 ? 2 : 1;
  out.payload_length = p[1];
  if (v2) {
    out.incompat_flags = p[2];
    out.seq = p[4];
    out.sysid = p[5];
    out.compid = p[6];
    out.msgid = static_cast<std::uint32_t>(p[7]) | (static_cast<std::uint32_t>(p[8]) << 8) |
                (static_cast<std::uint32_t>(p[9]) << 16);
  } else {
    out.incompat_flags = 0;
    out.seq = p[2];
    out.sysid = p[3];
    out.compid = p[4];
    out.msgid = p[5];
  }
  const std::size_t signature = (out.incompat_flags & kIncompatSigned) != 0 ? kSignatureBytes : 0;
  out.size = header + out.payload_length + kCrcBytes + signature;
  out.payload = p + header;
  out.verified = false;

  const MessageInfo* info = find(out.msgid);
  if (info == nullptr) return Check::kUnknownId;
  if (out.payload_length > info->max_length) return Check::kOversize;
  if (n < out.size) return Check::kNeedMore;
  std::uint16_t crc = crc16(p + 1, header - 1 + out.payload_length);
  crc = crc16(&info->crc_extra, 1, crc);
  if (crc != bytes::load_u16_le(p + header + out.payload_length)) return Check::kBadCrc;
  out.verified = true;
  return Check::kOk;
}

ParseResult MavlinkFramer::parse(const std::uint8_t* p, std::size_t n, bool at_end,
                                 std::size_t gap, MavlinkFrame& out,
                                 DecoderCounters& counters) const noexcept {
  if (!is_stx(p[0])) {
    std::size_t i = 1;
    while (i < n && !is_stx(p[i])) ++i;
    return ParseResult::bad(i);
  }
  switch (check(p, n, out)) {
    case Check::kOk:
      return ParseResult::frame(out.size);
    case Check::kNeedMore:
      return ParseResult::need_more();
    case Check::kOversize:
      ++counters.oversize;
      return ParseResult::bad(1);
    case Check::kBadCrc:
      ++counters.checksum_errors;
      return ParseResult::bad(1);
    case Check::kUnknownId:
      break;
  }

  // Unverifiable: unknown incompatibility flags change the framing, so only noise remains.
  if ((out.incompat_flags & ~kIncompatSigned) != 0) return ParseResult::bad(1);
  const std::size_t next = out.size + gap;
  if (n <= next) {
    if (!at_end) return ParseResult::need_more();
    if (n < out.size) return ParseResult::bad(1);
  } else if (!is_stx(p[next])) {
    return ParseResult::bad(1);
  }
  for (std::size_t q = 1; q < out.size && q < n; ++q) {
    if (!is_stx(p[q])) continue;
    MavlinkFrame inner;
    const Check c = check(p + q, n - q, inner);
    if (c == Check::kOk) return ParseResult::bad(q);
    if (c == Check::kNeedMore && !at_end) return ParseResult::need_more();
  }
  ++counters.unknown_messages;
  return ParseResult::frame(out.size);
}

}  // namespace imucal::protocol
