// MAVLink: the stream builder shared with .tlog, and the raw-frame case.
#include "garbage_mavlink.hpp"

#include "protocol/mavlink_crc.hpp"
#include "protocol/mavlink_decoder.hpp"
#include "protocol/mavlink_encoder.hpp"
#include "protocol/mavlink_framer.hpp"
#include "protocol/mavlink_messages.hpp"
#include "protocol/tlog_decoder.hpp"

namespace imucal::garbage {

namespace {

std::uint8_t non_stx_byte(Rng& rng) {
  std::uint8_t b = rng.byte();
  while (p::mavlink::is_stx(b)) b = rng.byte();
  return b;
}

// A real frame's header: total size from its length and incompat flags.
std::size_t mavlink_frame_size(const std::uint8_t* f) {
  namespace mv = p::mavlink;
  const bool v2 = f[0] == mv::kStxV2;
  const std::size_t header = v2 ? mv::kHeaderBytesV2 : mv::kHeaderBytesV1;
  const bool signed_frame = v2 && (f[2] & mv::kIncompatSigned) != 0;
  return header + f[1] + mv::kCrcBytes + (signed_frame ? mv::kSignatureBytes : 0);
}

}  // namespace

MavlinkStream build_mavlink(Rng& rng, bool tlog) {
  namespace mv = p::mavlink;
  MavlinkStream m;
  const std::size_t target = garbage_target_bytes();
  p::MavlinkEncoderOptions o1, o2;
  o1.version = 1;
  p::MavlinkEncoder v1(o1), v2(o2);
  const p::MavlinkFramer framer;
  const std::size_t prefix = tlog ? p::TlogDecoder::kTimestampBytes : 0;
  std::uint64_t tlog_us = 1'700'000'000'000'000ull;
  struct Decoy {
    std::size_t at;  // its start marker
    bool oversize;
  };
  std::vector<Decoy> decoys;
  auto push_garbage = [&](std::size_t n) {
    for (std::size_t g = 0; g < n; ++g) m.stream.push_back(non_stx_byte(rng));
  };
  for (int k = 0; m.stream.size() - m.clean.size() < target; ++k) {
    const std::size_t gap = gap_bytes(rng);
    push_garbage(gap);
    if (rng.one_in(4)) {
      // A decoy: a real frame cut short (no other start marker in it), or its header with an
      // oversize length; behind the timestamp-sized gap a .tlog reader aligns on.
      ImuSample s = make_sample(rng, k);
      Bytes f;
      (rng.one_in(2) ? v1 : v2).encode_scaled_imu(s, f);
      const std::size_t header = f[0] == mv::kStxV2 ? mv::kHeaderBytesV2 : mv::kHeaderBytesV1;
      const bool oversize = rng.one_in(3);
      std::size_t keep = oversize ? header : rng.between(header, f.size() - 1);
      if (oversize) f[1] = 255;  // SCALED_IMU has at most 24 payload bytes
      bool clean_decoy = true;
      for (std::size_t i = 1; i < keep; ++i) clean_decoy = clean_decoy && !mv::is_stx(f[i]);
      if (clean_decoy) {
        push_garbage(prefix);
        decoys.push_back({m.stream.size(), oversize});
        m.stream.insert(m.stream.end(), f.begin(), f.begin() + static_cast<std::ptrdiff_t>(keep));
      }
    }
    m.real.resize(m.stream.size(), 0);

    const ImuSample s = make_sample(rng, k);
    Bytes f;
    p::MavlinkEncoder& enc = rng.one_in(3) ? v1 : v2;
    switch (rng.below(3)) {
      case 0: enc.encode_highres_imu(s, f); break;
      case 1: enc.encode_scaled_imu(s, f); break;
      default: enc.encode_raw_imu(s, f); break;
    }
    Bytes record;
    if (tlog) {
      bool ok = false;
      while (!ok) {
        ++tlog_us;
        ok = true;
        for (int b = 0; b < 8; ++b) ok = ok && !mv::is_stx(static_cast<std::uint8_t>(tlog_us >> (56 - 8 * b)));
      }
      for (int b = 0; b < 8; ++b) record.push_back(static_cast<std::uint8_t>(tlog_us >> (56 - 8 * b)));
      tlog_us += 5000;
    }
    record.insert(record.end(), f.begin(), f.end());
    m.stream.insert(m.stream.end(), record.begin(), record.end());
    m.clean.insert(m.clean.end(), record.begin(), record.end());
    m.real.resize(m.stream.size(), 1);
    m.expected.push_back(s);
  }
  push_garbage(100);
  m.real.resize(m.stream.size(), 0);

  // A cut-off decoy read on into what follows could pass its CRC (1 in 65536): make it garbage.
  for (const Decoy& d : decoys) {
    const std::uint8_t* f = &m.stream[d.at];
    if (d.oversize) {
      ++m.oversize;
      continue;
    }
    const std::size_t size = mavlink_frame_size(f);
    if (d.at + size > m.stream.size()) continue;  // cut off by the end: never complete
    const bool v2f = f[0] == mv::kStxV2;
    const std::size_t header = v2f ? mv::kHeaderBytesV2 : mv::kHeaderBytesV1;
    const std::uint32_t msgid = v2f ? static_cast<std::uint32_t>(f[7] | (f[8] << 8) | (f[9] << 16)) : f[5];
    const mv::MessageInfo* info = framer.find(msgid);
    if (info == nullptr) {
      ADD_FAILURE() << "decoy of unknown message " << msgid;
      continue;
    }
    std::uint16_t crc = mv::crc16(f + 1, header - 1 + f[1]);
    crc = mv::crc16(&info->crc_extra, 1, crc);
    const std::uint16_t wire = static_cast<std::uint16_t>(f[header + f[1]] | (f[header + f[1] + 1] << 8));
    if (crc == wire) {
      m.stream[d.at] = 0x00;
      continue;
    }
    ++m.truncated;
  }
  for (std::size_t i = 0; i < m.stream.size(); ++i) {
    if (m.real[i] == 0) {
      ++m.garbage;
      if (i == 0 || m.real[i - 1] != 0) ++m.runs;
    }
  }
  return m;
}

void expect_mavlink_counters(const MavlinkStream& m, const Outcome& run) {
  EXPECT_EQ(run.bytes_fed, m.stream.size());
  expect_counters(run.counters, {.bytes = m.stream.size(),
                                 .frames = m.expected.size(),
                                 .samples = m.expected.size(),
                                 .checksum_errors = m.truncated,
                                 .resyncs = m.runs,
                                 .discarded_bytes = m.garbage,
                                 .oversize = m.oversize});
}

namespace {

void mavlink_garbage() { run_mavlink_garbage<p::MavlinkDecoder>("mavlink", 0x3A71'0002, false); }

const GarbageRegistration kMavlinkGarbage("mavlink", "mavlink", mavlink_garbage);

}  // namespace

}  // namespace imucal::garbage
