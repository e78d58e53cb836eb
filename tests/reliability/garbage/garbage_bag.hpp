#pragma once

#include <functional>
#include <memory>

#include "garbage_support.hpp"

namespace imucal::garbage {

// ROS bags: an MCAP file (a ROS 2 bag written by @mcap/core, tests/protocol/mcap_vectors.js) and
// a ROS 1 bag with bz2 chunks (ROS's rosbag, tests/protocol/rosbag_vectors.py). Noise before the
// magic is skipped; noise inside the file breaks the chunk it lands in, whose CRC-32 (MCAP) or
// bz2 stream then fails, or the record structure, which loses what follows; either way it
// invents nothing.
struct BagGarbageCase {
  const char* name;
  const char* writer;   // run in tests/ with the CSV and the output path
  std::uint8_t magic0;  // the magic's first byte, kept out of the noise before it
  std::uint8_t marker;  // a byte at whose places the noise bursts go
};

void bag_garbage_test(const BagGarbageCase& c, const std::function<std::unique_ptr<p::Decoder>()>& make);

}  // namespace imucal::garbage
