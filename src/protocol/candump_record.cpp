#include "protocol/candump_record.hpp"

#include <cstdio>
#include <cstring>

namespace imucal::protocol {

namespace {

int hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

bool is_space(char c) { return c == ' ' || c == '\t'; }

// Parses "<id>#<data>" / "<id>##<flags><data>" / "<id>#R[dlc]" [ "_<dlc>" ].
bool parse_frame(std::string_view s, CandumpRecord& out) {
  const std::size_t hash = s.find('#');
  if (hash != 3 && hash != 8) return false;
  std::uint32_t id = 0;
  for (std::size_t i = 0; i < hash; ++i) {
    const int d = hex_value(s[i]);
    if (d < 0) return false;
    id = (id << 4) | static_cast<std::uint32_t>(d);
  }
  CanFdFrame& f = out.frame;
  f = {};
  if (hash == 3) {
    if (id > kCanSffMask) return false;
    f.can_id = id;
  } else {
    // 8 digits: extended id, or an error frame (the error flag is part of the number).
    f.can_id = (id & kCanErrFlag) != 0 ? (id & (kCanErrFlag | kCanEffMask))
                                       : ((id & kCanEffMask) | kCanEffFlag);
    if ((id & ~(kCanErrFlag | kCanEffMask)) != 0) return false;
  }
  std::size_t pos = hash + 1;
  out.fd = pos < s.size() && s[pos] == '#';
  std::size_t max_len = kCanMaxDataBytes;
  if (out.fd) {
    ++pos;
    if (pos >= s.size()) return false;
    const int flags = hex_value(s[pos++]);
    if (flags < 0) return false;
    f.flags = static_cast<std::uint8_t>(flags);
    max_len = kCanFdMaxDataBytes;
  } else if (pos < s.size() && (s[pos] == 'R' || s[pos] == 'r')) {
    f.can_id |= kCanRtrFlag;
    ++pos;
    if (pos < s.size()) {
      const int dlc = hex_value(s[pos]);
      if (dlc < 0 || dlc > 8) return false;
      f.len = static_cast<std::uint8_t>(dlc);
      ++pos;
    }
    return pos == s.size();
  }
  std::size_t len = 0;
  while (pos < s.size() && s[pos] != '_') {
    if (s[pos] == '.') {
      ++pos;
      continue;
    }
    if (pos + 1 >= s.size() || len >= max_len) return false;
    const int hi = hex_value(s[pos]);
    const int lo = hex_value(s[pos + 1]);
    if (hi < 0 || lo < 0) return false;
    f.data[len++] = static_cast<std::uint8_t>(hi * 16 + lo);
    pos += 2;
  }
  f.len = static_cast<std::uint8_t>(len);
  if (pos < s.size()) {
    // "_<dlc>": a classic 8-byte frame sent with DLC 9..15; the payload is unchanged.
    if (out.fd || len != 8 || pos + 2 != s.size() || hex_value(s[pos + 1]) < 9) return false;
  }
  return true;
}

}  // namespace

CandumpLine parse_candump_line(std::string_view line, CandumpRecord& out) noexcept {
  while (!line.empty() && (is_space(line.back()) || line.back() == '\r' || line.back() == '\n')) {
    line.remove_suffix(1);
  }
  std::size_t pos = 0;
  while (pos < line.size() && is_space(line[pos])) ++pos;
  line.remove_prefix(pos);
  if (line.empty() || line[0] == '#' || line[0] == ';' || line.rfind("DROPCOUNT", 0) == 0) {
    return CandumpLine::kSkip;
  }
  if (line[0] != '(') return CandumpLine::kInvalid;

  // (seconds.fraction)
  pos = 1;
  std::int64_t seconds = 0;
  std::size_t digits = 0;
  while (pos < line.size() && line[pos] >= '0' && line[pos] <= '9') {
    if (++digits > 10) return CandumpLine::kInvalid;  // candump writes %010lu
    seconds = seconds * 10 + (line[pos++] - '0');
  }
  if (digits == 0 || pos >= line.size() || line[pos] != '.') return CandumpLine::kInvalid;
  ++pos;
  std::int64_t fraction_ns = 0;
  std::int64_t scale = 100'000'000;
  digits = 0;
  while (pos < line.size() && line[pos] >= '0' && line[pos] <= '9') {
    if (++digits > 9) return CandumpLine::kInvalid;
    fraction_ns += (line[pos++] - '0') * scale;
    scale /= 10;
  }
  if (digits == 0 || pos >= line.size() || line[pos] != ')') return CandumpLine::kInvalid;
  ++pos;
  if (seconds > 9'000'000'000) return CandumpLine::kInvalid;  // beyond int64 nanoseconds
  out.time_ns = seconds * 1'000'000'000 + fraction_ns;

  // interface
  if (pos >= line.size() || !is_space(line[pos])) return CandumpLine::kInvalid;
  while (pos < line.size() && is_space(line[pos])) ++pos;
  const std::size_t if_begin = pos;
  while (pos < line.size() && !is_space(line[pos])) ++pos;
  const std::size_t if_len = pos - if_begin;
  if (if_len == 0 || if_len >= sizeof out.interface) return CandumpLine::kInvalid;
  std::memcpy(out.interface, line.data() + if_begin, if_len);
  out.interface[if_len] = '\0';

  // frame, then anything (ignored)
  while (pos < line.size() && is_space(line[pos])) ++pos;
  const std::size_t frame_begin = pos;
  while (pos < line.size() && !is_space(line[pos])) ++pos;
  if (!parse_frame(line.substr(frame_begin, pos - frame_begin), out)) return CandumpLine::kInvalid;
  return CandumpLine::kFrame;
}

std::size_t format_candump_line(const CandumpRecord& r, char* buf, std::size_t size) {
  static constexpr char kHex[] = "0123456789ABCDEF";
  const CanFdFrame& f = r.frame;
  const long long seconds = r.time_ns / 1'000'000'000;
  const long long micros = (r.time_ns % 1'000'000'000) / 1000;
  int n = std::snprintf(buf, size, "(%010lld.%06lld) %s ", seconds, micros,
                        r.interface[0] != '\0' ? r.interface : "can0");
  if (n < 0 || static_cast<std::size_t>(n) >= size) return 0;
  std::size_t pos = static_cast<std::size_t>(n);
  auto put = [&](char c) {
    if (pos + 1 < size) buf[pos++] = c;
  };
  if ((f.can_id & (kCanEffFlag | kCanErrFlag)) != 0) {
    const std::uint32_t id = f.can_id & (kCanErrFlag | kCanEffMask);
    for (int shift = 28; shift >= 0; shift -= 4) put(kHex[(id >> shift) & 0xF]);
  } else {
    const std::uint32_t id = f.can_id & kCanSffMask;
    for (int shift = 8; shift >= 0; shift -= 4) put(kHex[(id >> shift) & 0xF]);
  }
  put('#');
  if (r.fd) {
    put('#');
    put(kHex[f.flags & 0xF]);
  } else if ((f.can_id & kCanRtrFlag) != 0) {
    put('R');
    if (f.len > 0) put(kHex[f.len & 0xF]);
    buf[pos] = '\0';
    return pos;
  }
  const std::size_t len = std::min<std::size_t>(f.len, r.fd ? kCanFdMaxDataBytes : kCanMaxDataBytes);
  for (std::size_t i = 0; i < len; ++i) {
    put(kHex[f.data[i] >> 4]);
    put(kHex[f.data[i] & 0xF]);
  }
  buf[pos] = '\0';
  return pos;
}

std::string format_candump_line(const CandumpRecord& record) {
  char buf[256];
  return std::string(buf, format_candump_line(record, buf, sizeof buf));
}

}  // namespace imucal::protocol
