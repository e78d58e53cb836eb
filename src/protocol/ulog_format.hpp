// PX4 ULog (.ulg): the byte layout the decoder relies on. Source: the ULog file format
// specification in the PX4 user guide ("ULog File Format", docs.px4.io); protocols/ulog/README.md
// repeats it with the topics and fields read.
//
//   file header (16 bytes):  'U' 'L' 'o' 'g' 0x01 0x12 0x35 | version u8 | timestamp u64 (us)
//   every message:           msg_size u16 (payload bytes) | msg_type u8 | payload
//   little-endian throughout; structs are packed, in the order of their format definition.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string_view>

namespace imucal::protocol::ulog {

inline constexpr std::array<std::uint8_t, 7> kMagic = {'U', 'L', 'o', 'g', 0x01, 0x12, 0x35};
inline constexpr std::size_t kFileHeaderBytes = 16;
inline constexpr std::size_t kMessageHeaderBytes = 3;
inline constexpr std::size_t kMaxPayloadBytes = 0xFFFF;

// Message types (the msg_type byte).
inline constexpr std::uint8_t kFlagBits = 'B';      // compat[8] incompat[8] appended_offsets u64[3]
inline constexpr std::uint8_t kFormat = 'F';        // "name:type field;type field;..."
inline constexpr std::uint8_t kInfo = 'I';          // key_len u8, "type key", value
inline constexpr std::uint8_t kInfoMultiple = 'M';  // is_continued u8, key_len u8, key, value
inline constexpr std::uint8_t kParameter = 'P';     // as 'I'
inline constexpr std::uint8_t kParameterDefault = 'Q';  // default_types u8, key_len u8, key, value
inline constexpr std::uint8_t kAddLogged = 'A';     // multi_id u8, msg_id u16, topic name
inline constexpr std::uint8_t kRemoveLogged = 'R';  // msg_id u16
inline constexpr std::uint8_t kData = 'D';          // msg_id u16, the topic's struct
inline constexpr std::uint8_t kLogging = 'L';       // level u8, timestamp u64, text
inline constexpr std::uint8_t kLoggingTagged = 'C'; // level u8, tag u16, timestamp u64, text
inline constexpr std::uint8_t kSync = 'S';          // kSyncMagic
inline constexpr std::uint8_t kDropout = 'O';       // duration u16 (ms of lost data)

inline constexpr std::array<std::uint8_t, 8> kSyncMagic = {0x2F, 0x73, 0x13, 0x20,
                                                           0x25, 0x0C, 0xBB, 0x12};

// Flag bits: offsets inside the 'B' payload.
inline constexpr std::size_t kIncompatFlagsOffset = 8;
inline constexpr std::size_t kAppendedOffsetsOffset = 16;
inline constexpr std::size_t kAppendedOffsetCount = 3;
inline constexpr std::size_t kFlagBitsBytes = 40;
inline constexpr std::uint8_t kIncompatDataAppended = 0x01;  // incompat_flags[0] bit 0

// A PX4 relative timestamp (int32 us) that marks the sensor as not updated.
inline constexpr std::int32_t kRelativeTimestampInvalid = 0x7FFFFFFF;

inline constexpr double kMicroteslaPerGauss = 100.0;

constexpr bool is_message_type(std::uint8_t t) {
  switch (t) {
    case kFlagBits: case kFormat: case kInfo: case kInfoMultiple: case kParameter:
    case kParameterDefault: case kAddLogged: case kRemoveLogged: case kData: case kLogging:
    case kLoggingTagged: case kSync: case kDropout:
      return true;
    default:
      return false;
  }
}

// Size in bytes of a basic field type, 0 if `type` is not one (then it names a nested format).
constexpr std::size_t basic_type_bytes(std::string_view type) {
  if (type == "int8_t" || type == "uint8_t" || type == "bool" || type == "char") return 1;
  if (type == "int16_t" || type == "uint16_t") return 2;
  if (type == "int32_t" || type == "uint32_t" || type == "float") return 4;
  if (type == "int64_t" || type == "uint64_t" || type == "double") return 8;
  return 0;
}

}  // namespace imucal::protocol::ulog
