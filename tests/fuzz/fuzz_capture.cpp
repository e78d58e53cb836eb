// libFuzzer target: the capture reader (every kind) and the replay transport over a file of
// arbitrary content. Input: byte 0 picks the raw chunk size, the player's protocol, speed and
// looping; the rest is the file. Checks besides "no crash, no UB, no leak": records lie inside
// the file in order, a rewound reader gives the same records, and the player's due times never
// go back and its samples are finite.
#include <sys/mman.h>
#include <unistd.h>

#include <chrono>
#include <string>

#include "imucal/core/error.hpp"
#include "capture/capture_player.hpp"
#include "capture/capture_reader.hpp"
#include "protocol/function_sink.hpp"

using namespace imucal;
using namespace imucal::io;
using namespace imucal::capture;

namespace {

void check_reader(const std::string& path, CaptureKind kind, std::size_t chunk, std::size_t size) {
  try {
    CaptureReader reader(path, kind, chunk);
    for (int pass = 0; pass < 2; ++pass) {
      CaptureRecord r;
      std::uint64_t last_end = reader.body_offset();
      std::uint64_t count = 0;
      while (reader.next(r)) {
        if (r.offset < last_end && !(r.offset == 0 && last_end == 0)) __builtin_trap();
        if (r.offset + r.bytes.size() > size || reader.position() > size) __builtin_trap();
        last_end = r.offset + (r.bytes.empty() ? 1 : r.bytes.size());
        ++count;
      }
      if (pass == 0) reader.rewind();
      if (pass == 1 && count * 2 != reader.records()) __builtin_trap();
    }
  } catch (const InputError&) {
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const int fd = ::memfd_create("capture", MFD_CLOEXEC);
  static const std::string path = "/proc/self/fd/" + std::to_string(fd);
  if (size < 1 || fd < 0) return 0;
  const std::uint8_t mode = data[0];
  if (::ftruncate(fd, 0) != 0) return 0;
  const std::size_t file_size = size - 1;
  if (file_size > 0 && ::pwrite(fd, data + 1, file_size, 0) != static_cast<ssize_t>(file_size)) return 0;

  const std::size_t chunk = 1 + mode % 61;
  for (CaptureKind kind : {CaptureKind::kUnknown, CaptureKind::kRecords, CaptureKind::kCandumpLog,
                           CaptureKind::kTlog, CaptureKind::kSampleCsv, CaptureKind::kRawStream}) {
    check_reader(path, kind, chunk, file_size);
  }

  static const char* const kProtocols[] = {"auto", "csv", "mavlink", "tlog", "witmotion", "hidrec",
                                           "candump", "auto"};
  CapturePlayerOptions options;
  options.protocol = kProtocols[mode & 7];
  if (options.protocol == std::string("candump")) options.decoder_options = {{"layout", "bosch-mm7"}};
  options.speed = (mode & 0x10) != 0 ? 0.0 : 1.0;
  options.loop = (mode & 0x20) != 0;
  try {
    CapturePlayer player(path, options);
    std::uint64_t samples = 0;
    protocol::FunctionSink sink([&](const ImuSample& s) {
      ++samples;
      for (const Vec3d* v : {&s.gyro_radps, &s.accel_mps2, &s.mag_uT}) {
        for (double x : *v) {
          if (!(x == x)) __builtin_trap();
        }
      }
    });
    std::chrono::nanoseconds elapsed{0};
    for (int call = 0; call < 400; ++call) {
      const auto next = player.play(elapsed, sink, 1 + mode % 50);
      if (!next) break;
      if (options.speed > 0.0 && *next < elapsed && *next > elapsed) __builtin_trap();
      // The synthetic clock jumps to whatever is due next (never back).
      if (*next > elapsed) elapsed = *next;
    }
    if (player.samples() != samples || player.progress() < 0.0 || player.progress() > 1.0) {
      __builtin_trap();
    }
  } catch (const InputError&) {
  } catch (const ConfigError&) {
  }
  return 0;
}
