// An ArduPilot DataFlash log written by hand, after LogStructure.h: messages of 0xA3 0x95, a
// type and its fields, described by FMT, and scaled through UNIT, MULT and FMTU.
#pragma once

#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

namespace imucal::examples {

class DataflashWriter {
 public:
  using Bytes = std::vector<std::uint8_t>;

  void fmt(std::uint8_t type, std::uint8_t length, const std::string& name, const std::string& format,
           const std::string& labels) {
    Bytes p{type, length};
    append_text(p, name, 4);
    append_text(p, format, 16);
    append_text(p, labels, 64);
    message(128, p);
  }
  void message(std::uint8_t type, const Bytes& payload) {
    bytes_.push_back(0xA3);
    bytes_.push_back(0x95);
    bytes_.push_back(type);
    bytes_.insert(bytes_.end(), payload.begin(), payload.end());
  }
  static void append_text(Bytes& b, const std::string& text, std::size_t width) {
    for (std::size_t i = 0; i < width; ++i) b.push_back(i < text.size() ? text[i] : 0);
  }
  template <typename T>
  static void put(Bytes& b, T value) {
    std::uint8_t raw[sizeof(T)];
    std::memcpy(raw, &value, sizeof(T));
    b.insert(b.end(), raw, raw + sizeof(T));
  }
  Bytes& bytes() { return bytes_; }

 private:
  Bytes bytes_;
};

inline constexpr std::uint8_t kDataflashUnit = 177, kDataflashMult = 178, kDataflashFmtu = 179,
                               kDataflashImu = 162, kDataflashMag = 117;

// A log as ArduPilot 4.x writes one: the description first, then records.
inline DataflashWriter dataflash_described_log(const std::string& gyro_unit_id = "E") {
  DataflashWriter w;
  w.fmt(128, 89, "FMT", "BBnNZ", "Type,Length,Name,Format,Columns");
  w.fmt(kDataflashUnit, 3 + 8 + 1 + 64, "UNIT", "QbZ", "TimeUS,Id,Label");
  w.fmt(kDataflashMult, 3 + 8 + 1 + 8, "MULT", "Qbd", "TimeUS,Id,Mult");
  w.fmt(kDataflashFmtu, 3 + 8 + 1 + 16 + 16, "FMTU", "QBNN", "TimeUS,FmtType,UnitIds,MultIds");
  w.fmt(kDataflashImu, 3 + 8 + 1 + 24 + 2 + 1, "IMU", "QBffffffcB", "TimeUS,I,GyrX,GyrY,GyrZ,AccX,AccY,AccZ,T,GH");
  w.fmt(kDataflashMag, 3 + 8 + 1 + 6 + 1, "MAG", "QBhhhB", "TimeUS,I,MagX,MagY,MagZ,Health");
  const auto unit = [&](char id, const std::string& label) {
    DataflashWriter::Bytes p;
    DataflashWriter::put<std::uint64_t>(p, 0);
    p.push_back(static_cast<std::uint8_t>(id));
    DataflashWriter::append_text(p, label, 64);
    w.message(kDataflashUnit, p);
  };
  unit('s', "s");
  unit('#', "instance");
  unit('E', "rad/s");
  unit('k', "deg/s");
  unit('o', "m/s/s");
  unit('G', "Gauss");
  unit('O', "degC");
  unit('-', "");
  const auto mult = [&](char id, double m) {
    DataflashWriter::Bytes p;
    DataflashWriter::put<std::uint64_t>(p, 0);
    p.push_back(static_cast<std::uint8_t>(id));
    DataflashWriter::put<double>(p, m);
    w.message(kDataflashMult, p);
  };
  mult('F', 1e-6);
  mult('0', 1.0);
  mult('C', 1e-3);
  const auto fmtu = [&](std::uint8_t type, const std::string& units, const std::string& mults) {
    DataflashWriter::Bytes p;
    DataflashWriter::put<std::uint64_t>(p, 0);
    p.push_back(type);
    DataflashWriter::append_text(p, units, 16);
    DataflashWriter::append_text(p, mults, 16);
    w.message(kDataflashFmtu, p);
  };
  fmtu(kDataflashImu, "s#" + gyro_unit_id + gyro_unit_id + gyro_unit_id + "oooO-", "F-000000--");
  fmtu(kDataflashMag, "s#GGG-", "F-CCC-");
  return w;
}

}  // namespace imucal::examples
