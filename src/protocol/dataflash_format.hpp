// ArduPilot DataFlash binary logs (.bin): the byte layout the decoder relies on. Sources:
// ArduPilot's log format description (ardupilot.org, "Downloading and Analyzing Data Logs"
// and the onboard log message reference) and the format characters of
// libraries/AP_Logger/LogStructure.h; protocols/dataflash/README.md repeats them.
//
//   every message:  0xA3 0x95 | type u8 | fields packed little-endian, as its FMT says
//   FMT (type 128): type u8 | length u8 (whole message) | name char[4] | format char[16] |
//                   labels char[64] (comma-separated)
//   FMTU:  TimeUS Q | FmtType B | UnitIds char[16] | MultIds char[16]   (one char per field)
//   UNIT:  TimeUS Q | Id b (a char) | Label char[64]
//   MULT:  TimeUS Q | Id b (a char) | Mult d
#pragma once

#include <cstddef>
#include <cstdint>

namespace imucal::protocol::dataflash {

inline constexpr std::uint8_t kHead1 = 0xA3;
inline constexpr std::uint8_t kHead2 = 0x95;
inline constexpr std::size_t kHeaderBytes = 3;
inline constexpr std::size_t kMaxMessageBytes = 255;  // the FMT length field is one byte

inline constexpr std::uint8_t kFormatType = 128;
inline constexpr std::size_t kFormatMessageBytes = 89;
inline constexpr std::size_t kNameBytes = 4;
inline constexpr std::size_t kFormatBytes = 16;
inline constexpr std::size_t kLabelsBytes = 64;
// Offsets inside an FMT message (after the 3-byte header).
inline constexpr std::size_t kFmtTypeOffset = 0;
inline constexpr std::size_t kFmtLengthOffset = 1;
inline constexpr std::size_t kFmtNameOffset = 2;
inline constexpr std::size_t kFmtFormatOffset = 6;
inline constexpr std::size_t kFmtLabelsOffset = 22;

inline constexpr double kMicroteslaPerGauss = 100.0;
inline constexpr double kMicroteslaPerMilligauss = 0.1;

// Bytes of one field of format character `c`, 0 if `c` is not one.
constexpr std::size_t field_bytes(char c) {
  switch (c) {
    case 'b': case 'B': case 'M': return 1;
    case 'h': case 'H': case 'c': case 'C': return 2;
    case 'i': case 'I': case 'f': case 'e': case 'E': case 'L': return 4;
    case 'd': case 'q': case 'Q': return 8;
    case 'n': return 4;
    case 'N': return 16;
    case 'Z': return 64;
    case 'a': return 64;  // int16_t[32]
    default: return 0;
  }
}

// The scale a format character itself implies (c, C, e, E: hundredths; L: 1e-7 degrees), or 0
// when the field's FMTU multiplier applies instead.
constexpr double builtin_scale(char c) {
  switch (c) {
    case 'c': case 'C': case 'e': case 'E': return 0.01;
    case 'L': return 1e-7;
    default: return 0.0;
  }
}

}  // namespace imucal::protocol::dataflash
