// HID reports of our encoder, DualShock 4 and DualSense layouts, among records of every wrong kind.
#include <cmath>

#include "garbage_support.hpp"
#include "protocol/hid_decoder.hpp"
#include "protocol/hid_encoder.hpp"
#include "protocol/hid_layout.hpp"

namespace imucal::garbage {

namespace {

void hid_garbage_test(const char* layout_name, std::uint64_t seed) {
  Rng rng(seed);
  const std::size_t target = garbage_target_bytes();
  const p::HidLayout layout = p::HidLayout::load(layout_name);
  const p::HidEncoder encoder(layout);
  std::vector<Bytes> records, clean;
  std::vector<std::int64_t> arrivals, clean_arrivals;
  std::vector<ImuSample> expected;
  std::size_t garbage = 0, unknown = 0, malformed = 0, oversize = 0;
  const std::size_t report_bytes = encoder.encode(ImuSample{}, 0).size();
  for (int k = 0; garbage < target; ++k) {
    ImuSample s = make_sample(rng, k);
    s.present = layout.present_bits();
    for (std::size_t g = rng.below(2) == 0 ? rng.between(1, 10) : 0; g > 0; --g) {
      Bytes r;
      const std::size_t kind = rng.below(layout.report_id ? 4 : 3);
      if (kind == 0 && rng.one_in(50)) {  // beyond any HID report
        r.resize(rng.between(p::HidLayout::kMaxReportBytes + 1, p::HidLayout::kMaxReportBytes + 600));
        for (auto& b : r) b = rng.byte();
        ++oversize;
      } else if (kind <= 1) {  // the right id (if any), too short
        r.resize(rng.between(layout.report_id ? 1 : 0, layout.min_length - 1));
        for (auto& b : r) b = rng.byte();
        if (layout.report_id) r[0] = *layout.report_id;
        if (r.empty() && layout.report_id) {
          ++unknown;
        } else {
          ++malformed;
        }
      } else if (kind == 2) {  // a real report cut short
        r = encoder.encode(s, s.time_ns);
        r.resize(rng.between(layout.report_id ? 1 : 0, layout.min_length - 1));
        if (r.empty() && layout.report_id) {
          ++unknown;
        } else {
          ++malformed;
        }
      } else {  // another report id, of any size
        r.resize(rng.between(1, report_bytes + 20));
        for (auto& b : r) b = rng.byte();
        while (r[0] == *layout.report_id) r[0] = rng.byte();
        ++unknown;
      }
      garbage += r.size();
      records.push_back(std::move(r));
      arrivals.push_back(s.time_ns);
    }
    records.push_back(encoder.encode(s, s.time_ns));
    arrivals.push_back(s.time_ns);
    clean.push_back(records.back());
    clean_arrivals.push_back(s.time_ns);
    expected.push_back(s);
  }
  std::size_t total = 0;
  for (const Bytes& r : records) total += r.size();

  p::HidDecoder clean_decoder(layout);
  const Outcome clean_run = feed_records(clean_decoder, clean, &clean_arrivals);
  p::HidDecoder decoder(layout);
  const Outcome run = feed_records(decoder, records, &arrivals);
  report(layout_name, total, expected.size(), garbage, run);
  // The device clock starts at the first report's ticks: compare times to the clean decode,
  // and the steps between them to the source.
  Tolerance tol;
  tol.gyro_radps = 0.5 * layout.sensors[0].si_per_count * (1 + 1e-9);
  tol.accel_mps2 = 0.5 * layout.sensors[1].si_per_count * (1 + 1e-9);
  tol.mag_uT = 0.5 * layout.sensors[2].si_per_count * (1 + 1e-9);
  std::vector<ImuSample> shifted = expected;
  ASSERT_FALSE(clean_run.samples.empty());
  const std::int64_t origin = clean_run.samples[0].time_ns - expected[0].time_ns;
  const double tick_ns = static_cast<double>(layout.timestamp.tick_ns_num) /
                         static_cast<double>(layout.timestamp.tick_ns_den);
  for (auto& e : shifted) e.time_ns += origin;
  tol.time_lo_ns = -static_cast<std::int64_t>(std::ceil(2 * tick_ns));
  tol.time_hi_ns = static_cast<std::int64_t>(std::ceil(2 * tick_ns));
  expect_samples(run, shifted, clean_run.samples, tol, true);

  expect_counters(run.counters, {.bytes = total,
                                 .frames = expected.size(),
                                 .samples = expected.size(),
                                 .oversize = oversize,
                                 .unknown_messages = unknown,
                                 .malformed = malformed});
}

void hid_ds4_garbage() { hid_garbage_test("ds4", 0x41D0'0007); }
void hid_dualsense_garbage() { hid_garbage_test("dualsense", 0x41D0'0008); }

const GarbageRegistration kHidDs4Garbage("hid", "hid_ds4", hid_ds4_garbage);
const GarbageRegistration kHidDualSenseGarbage("hid", "hid_dualsense", hid_dualsense_garbage);

}  // namespace

}  // namespace imucal::garbage
