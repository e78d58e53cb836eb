// candump lines of our encoder's MM7.10 frames among garbage and foreign lines.
#include <cstring>

#include "can_example.hpp"
#include "garbage_can.hpp"
#include "garbage_lines.hpp"
#include "protocol/can_encoder.hpp"
#include "protocol/candump_decoder.hpp"
#include "protocol/candump_record.hpp"

namespace imucal::garbage {

namespace {

void candump_garbage() {
  const std::size_t max_line = p::CandumpDecoder::kMaxLineBytes;
  const p::CanEncoder encoder = mm7_encoder();
  const p::CanLayout& layout = encoder.layout();
  Rng rng(0xCA4D'0005);
  const std::size_t target = garbage_target_bytes();
  std::string stream, clean;
  std::vector<ImuSample> expected;
  LineCounts counts;
  auto line_of = [](std::int64_t time_ns, const p::CanFdFrame& frame) {
    p::CandumpRecord r;
    r.time_ns = time_ns;
    std::strcpy(r.interface, "can0");
    r.frame = frame;
    return p::format_candump_line(r) + "\n";
  };
  std::vector<p::CanFdFrame> frames;
  for (int k = 0; counts.garbage < target; ++k) {
    const ImuSample s = encoded_sample(encoder, rng, k, frames);
    for (const auto& f : frames) {
      // Garbage between any two lines, also inside a group: none of it touches the group.
      for (std::size_t g = rng.below(3) == 0 ? rng.between(1, 4) : 0; g > 0; --g) {
        std::string junk;
        bool malformed = false, unknown = false;
        switch (rng.below(7)) {
          case 0: {
            p::CanFdFrame other;
            other.can_id = foreign_can_id(rng, layout);
            other.len = static_cast<std::uint8_t>(rng.between(0, 8));
            for (auto& b : other.data) b = rng.byte();
            junk = line_of(s.time_ns, other);
            unknown = true;
            break;
          }
          case 1: {  // a layout id with too few data bytes for its signals
            p::CanFdFrame short_frame = f;
            short_frame.len = static_cast<std::uint8_t>(rng.between(0, static_cast<std::size_t>(f.len) - 1));
            junk = line_of(s.time_ns, short_frame);
            malformed = true;
            break;
          }
          case 2: {  // a remote frame of a layout id
            p::CanFdFrame remote = f;
            remote.can_id |= p::kCanRtrFlag;
            remote.len = 0;
            junk = line_of(s.time_ns, remote);
            unknown = true;
            break;
          }
          case 3:
            junk = rng.one_in(2) ? "# comment " + std::to_string(rng.next()) + "\n"
                                 : "DROPCOUNT: " + std::to_string(rng.below(100)) + "\n";
            break;
          default:
            junk = noise_line(rng, noise_length(rng, max_line));
            malformed = junk.size() > 1;
            break;
        }
        counts.add(junk, max_line, malformed, unknown);
        stream += junk;
      }
      const std::string line = line_of(s.time_ns, f);
      stream += line;
      clean += line;
      counts.framed_line();
    }
    expected.push_back(s);
  }
  const std::string tail = noise_line(rng, 50);
  counts.add(tail, max_line, true, false);
  stream += tail;

  const auto as_bytes = [](const std::string& s) {
    return std::span(reinterpret_cast<const std::uint8_t*>(s.data()), s.size());
  };
  p::CandumpDecoder clean_decoder(layout);
  const std::vector<ImuSample> clean_samples = decode_clean(clean_decoder, as_bytes(clean));
  p::CandumpDecoder decoder(layout);
  const Outcome run = feed_stream(decoder, as_bytes(stream), rng);
  report("candump", stream.size(), expected.size() * layout.messages.size(), counts.garbage, run);
  Tolerance tol = tolerance_of(examples::can_tolerance(layout));
  expect_samples(run, expected, clean_samples, tol, true);  // times: whole microseconds

  expect_counters(run.counters, counts.expected_counters(stream.size(), expected.size()));
}

const GarbageRegistration kCandumpGarbage("candump", "candump", candump_garbage);

}  // namespace

}  // namespace imucal::garbage
