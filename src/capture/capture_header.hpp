// The header of an imucal capture file (protocols/capture/README.md): what was recorded, from
// which transport, with which decoder settings, so that a capture replays without any other
// configuration. Stored as the JSON object of the file's first line:
//   imucal-capture 1 {"transport":"serial","protocol":"witmotion","options":{},...}\n
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

namespace imucal::capture {

// The serial line settings the bytes were received with (informational on replay; a raw dump's
// timing is derived from the baud rate).
struct SerialSettings {
  std::uint32_t baud = 115200;  // bit/s
  int data_bits = 8;            // 5..8
  std::string parity = "none";  // none | odd | even
  int stop_bits = 1;            // 1 | 2
  std::string flow_control = "none";  // none | hardware | software
};

struct CaptureHeader {
  static constexpr std::string_view kMagic = "imucal-capture";
  static constexpr int kVersion = 1;

  std::string transport = "serial";  // serial | hidraw: how the bytes were delivered
  std::string protocol;              // protocol_table() name: mavlink, witmotion, csv, hid, ...
  nlohmann::json options = nlohmann::json::object();  // the decoder's options (layout, ranges)
  SerialSettings serial;             // written for transport "serial" only
  std::string device;                // path or match of the recorded device, informational
  // Which clock the record times are on: "monotonic" (CLOCK_MONOTONIC of the recording
  // host), "realtime" (Unix time) or "simulation" (imucal sim, from 0).
  std::string clock = "monotonic";
  std::string created_utc;           // ISO 8601, informational
  std::string program;               // "imucal 0.1.0", informational

  // Records carry one datagram each (a HID report) rather than a chunk of a byte stream.
  bool datagrams() const { return transport == "hidraw"; }

  nlohmann::json to_json() const;
  // Throws InputError("SOURCE: header: KEY: ...") for a missing or ill-typed key. Keys it does
  // not know are kept out of the struct but are not an error (newer writers may add some).
  static CaptureHeader from_json(const nlohmann::json& json, std::string_view source);

  // The first line, newline included.
  std::string to_line() const;
};

}  // namespace imucal::capture
