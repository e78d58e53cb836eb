// Recognises files of kinds imucal does not read, by their magic bytes, so that an error can
// say what a file is instead of only that it is not a capture.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <string_view>

namespace imucal::io {

// "a ROS 1 bag", "an HDF5 file", ...; empty when the start matches no kind known here.
std::string_view name_foreign_file(std::span<const std::uint8_t> head);

// The message for a capture whose format is not recognised: names the kind when
// name_foreign_file() knows it, and lists what imucal reads.
std::string unrecognised_capture_message(const std::string& path,
                                         std::span<const std::uint8_t> head);

}  // namespace imucal::io
