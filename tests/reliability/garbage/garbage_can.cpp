// SocketCAN records of our encoder's MM7.10 frames among records of every wrong kind.
#include "can_example.hpp"
#include "garbage_can.hpp"
#include "protocol/can_decoder.hpp"
#include "protocol/can_encoder.hpp"

namespace imucal::garbage {

namespace {

void can_garbage() {
  Rng rng(0xCA40'0006);
  const std::size_t target = garbage_target_bytes();
  const p::CanEncoder encoder = mm7_encoder();
  const p::CanLayout& layout = encoder.layout();
  std::vector<Bytes> records, clean;
  std::vector<ImuSample> expected;
  std::vector<std::size_t> last_record;  // index of each sample's last frame
  std::size_t garbage = 0, frames = 0, unknown = 0, malformed = 0, oversize = 0, real_frames = 0;
  std::vector<p::CanFdFrame> group;
  for (int k = 0; garbage < target; ++k) {
    const ImuSample s = encoded_sample(encoder, rng, k, group);
    for (const auto& f : group) {
      for (std::size_t g = rng.below(2) == 0 ? rng.between(1, 12) : 0; g > 0; --g) {
        Bytes r;
        switch (rng.below(6)) {
          case 0: {  // neither struct can_frame nor struct canfd_frame
            std::size_t n = rng.between(0, 100);
            if (n == p::kCanMtu || n == p::kCanFdMtu) ++n;
            for (std::size_t i = 0; i < n; ++i) r.push_back(rng.byte());
            ++malformed;
            break;
          }
          case 1: {  // classic with len > 8, or FD with a length CAN FD does not have
            p::CanFdFrame bad = f;
            const bool fd = rng.one_in(2);
            if (fd) {
              do bad.len = rng.byte(); while (p::is_canfd_length(bad.len));
              r.resize(p::kCanFdMtu);
              std::memcpy(r.data(), &bad, p::kCanFdMtu);
            } else {
              r = can_record(bad, false);
              r[4] = static_cast<std::uint8_t>(rng.between(9, 255));
            }
            ++oversize;
            break;
          }
          case 2: {  // an id outside the layout
            p::CanFdFrame other;
            other.can_id = foreign_can_id(rng, layout);
            other.len = 8;
            for (auto& b : other.data) b = rng.byte();
            r = can_record(other, rng.one_in(4));
            ++frames;
            ++unknown;
            break;
          }
          case 3: {  // a layout id as an error or remote frame
            p::CanFdFrame flagged = f;
            flagged.can_id |= rng.one_in(2) ? p::kCanErrFlag : p::kCanRtrFlag;
            r = can_record(flagged, rng.one_in(4));
            ++frames;
            ++unknown;
            break;
          }
          case 4: {  // a layout id as an extended id: another frame
            p::CanFdFrame ext = f;
            ext.can_id |= p::kCanEffFlag;
            r = can_record(ext, rng.one_in(4));
            ++frames;
            ++unknown;
            break;
          }
          default: {  // a layout id too short for its signals
            p::CanFdFrame short_frame = f;
            short_frame.len = static_cast<std::uint8_t>(rng.between(0, static_cast<std::size_t>(f.len) - 1));
            r = can_record(short_frame, rng.one_in(4));
            ++frames;
            ++malformed;
            break;
          }
        }
        garbage += r.size();
        records.push_back(std::move(r));
      }
      records.push_back(can_record(f, rng.one_in(4)));
      clean.push_back(records.back());
      ++frames;
      ++real_frames;
    }
    last_record.push_back(records.size() - 1);
    expected.push_back(s);
  }
  std::size_t total = 0;
  for (const Bytes& r : records) total += r.size();

  p::CanDecoder clean_decoder(layout);
  const Outcome clean_run = feed_records(clean_decoder, clean);
  p::CanDecoder decoder(layout);
  const Outcome run = feed_records(decoder, records);
  report("can", total, real_frames, garbage, run);
  // Samples carry the arrival time of their group's last frame (its record index here).
  for (std::size_t i = 0; i < expected.size(); ++i) {
    expected[i].time_ns = static_cast<std::int64_t>(last_record[i]);
  }
  expect_samples(run, expected, clean_run.samples, tolerance_of(examples::can_tolerance(layout)), false);

  expect_counters(run.counters, {.bytes = total,
                                 .frames = frames,
                                 .samples = expected.size(),
                                 .oversize = oversize,
                                 .unknown_messages = unknown,
                                 .malformed = malformed});
}

const GarbageRegistration kCanGarbage("can", "can_records", can_garbage);

}  // namespace

}  // namespace imucal::garbage
