// Garbage: for every protocol of the protocol table, about 10 MB of
// random bytes (stream protocols) or random records (datagram protocols) with thousands of
// frames from our own encoders interleaved at random positions, fed in random chunks of 1..4096
// bytes (streams) or one record per call (datagrams). Every valid frame must come out, in order,
// equal to what was encoded within the wire format's quantisation and bit for bit equal to a
// clean decode of the frames alone, and every counter must match what the garbage contains.
//
// Exactness. Random bytes can, by chance, contain a frame that passes the protocol's check
// (WitMotion's 8-bit sum passes one random `0x55, type` candidate in 256, about 10 per 10 MB;
// MAVLink's CRC-16 one candidate in 65536), and such a false frame may also swallow a real frame
// that starts inside it. Allowing "extra" frames would make the assertions statistical, so instead the garbage is
// built so that no false frame can exist, and the expected counters are then exact:
//  - WitMotion: fully random bytes (sync bytes, valid types and failing checksums included);
//    after building, every position that is not a real frame's start and whose 11 bytes include
//    a garbage byte is checked with an independent validity test, and a garbage byte is changed
//    wherever a frame would pass (a few per 10 MB). Candidates made only of bytes of two back to
//    back real frames are never looked at (the first frame is accepted whole). So
//    checksum_errors equals the number of garbage `0x55, type` candidates, exactly.
//  - MAVLink and .tlog: garbage never holds a start marker (0xFE/0xFD), so it cannot start a
//    frame; decoys (real frames cut short, and headers claiming an oversize payload) exercise the
//    CRC and length checks and resync. A decoy whose claimed frame, read on into the bytes that
//    follow, would pass its CRC is turned into plain garbage before the stream is used.
//  - CSV and candump lines: every garbage line starts with '~' (no number, no candump record)
//    and contains no '_' or '(' (so it cannot be a header), plus well-formed lines the decoder
//    must reject or ignore (unknown ids, short data, remote frames, comments, oversize lines).
//  - HID and CAN records: garbage records have the wrong size, the wrong report id, too short a
//    payload, invalid lengths, flags or identifiers outside the layout, never a layout id with a
//    usable payload (which would be a valid frame by definition).
// The formats without a checksum (ULog, DataFlash, WitMotion's combined records, ROS bags) are
// damaged instead, and must invent nothing (garbage/garbage_logs.hpp).
// The random generator is our own (splitmix64), so the streams are the same with any standard
// library. IMUCAL_GARBAGE_MB scales the garbage per protocol (default 10; e.g. 2 under
// sanitizers).
//
// Each protocol's cases are in garbage/garbage_NAME.cpp, registered under the table row's name;
// the suite runs them for the rows of the table, so a row without a case fails here
// (table/garbage_streams.protocol/NAME) until its file exists.
#include <gtest/gtest.h>

#include <ostream>
#include <string>
#include <vector>

#include "garbage/garbage_support.hpp"
#include "protocol/protocol_descriptor.hpp"

namespace imucal::garbage {

namespace {

struct GarbageCase {
  std::string protocol;  // a row of the table
  std::string label;     // the test's name
  GarbageCaseRun run = nullptr;
};

std::vector<GarbageCase>& registered_cases() {
  static std::vector<GarbageCase> cases;
  return cases;
}

}  // namespace

GarbageRegistration::GarbageRegistration(const char* protocol, const char* label, GarbageCaseRun run) {
  registered_cases().push_back({protocol, label, run});
}

namespace {

// The cases of every row of the table, in the table's order; a row without one gives a case
// that fails.
std::vector<GarbageCase> cases_of_the_table() {
  std::vector<GarbageCase> cases;
  for (const p::ProtocolDescriptor& row : p::protocol_table()) {
    bool found = false;
    for (const GarbageCase& c : registered_cases()) {
      if (c.protocol != row.name) continue;
      cases.push_back(c);
      found = true;
    }
    if (!found) cases.push_back({std::string(row.name), std::string(row.name), nullptr});
  }
  return cases;
}

// gtest prints the case in the test's name: its row.
void PrintTo(const GarbageCase& c, std::ostream* os) { *os << c.protocol; }

class garbage_streams : public ::testing::TestWithParam<GarbageCase> {};

TEST_P(garbage_streams, protocol) {
  const GarbageCase& c = GetParam();
  ASSERT_NE(c.run, nullptr) << "no garbage case for the protocol \"" << c.protocol
                            << "\": tests/reliability/garbage/garbage_" << c.protocol << ".cpp registers it";
  c.run();
}

INSTANTIATE_TEST_SUITE_P(table, garbage_streams, ::testing::ValuesIn(cases_of_the_table()),
                         [](const ::testing::TestParamInfo<GarbageCase>& garbage_case) { return garbage_case.param.label; });

// Every case belongs to a row of the table (a renamed row leaves none behind).
TEST(garbage_cases, name_rows_of_the_table) {
  for (const GarbageCase& c : registered_cases()) {
    EXPECT_NE(p::find_protocol(c.protocol), nullptr) << c.label << ": no row \"" << c.protocol << "\"";
  }
}

}  // namespace

}  // namespace imucal::garbage
