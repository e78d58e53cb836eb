// .tlog: the MAVLink garbage with each packet in its timestamped record.
#include "garbage_mavlink.hpp"
#include "protocol/tlog_decoder.hpp"

namespace imucal::garbage {

namespace {

void tlog_garbage() { run_mavlink_garbage<p::TlogDecoder>("tlog", 0x7106'0003, true); }

const GarbageRegistration kTlogGarbage("tlog", "tlog", tlog_garbage);

}  // namespace

}  // namespace imucal::garbage
